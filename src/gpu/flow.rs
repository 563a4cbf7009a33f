//! The soil-flow passes: the deposit and the repose sweeps over the listed tiles, each
//! sweep reading the tiles' copy in the cell texture (flow.wgsl).

use super::*;

impl GpuKernels {
    /// The flow kernels' neighbour table and bind groups for a list with sweeps.
    pub(super) fn prepare_flow(&mut self, i: &StepInputs) {
        let nbr = i.nbr;
        if nbr.len() > self.nbr_cap {
            self.nbr_cap = nbr.len().next_power_of_two();
            self.nbr = storage(
                &self.device,
                "flow neighbours",
                (self.nbr_cap * 16) as u64,
                wgpu::BufferUsages::empty(),
            );
            self.flow_bind = None;
        }
        self.queue
            .write_buffer(&self.nbr, 0, bytemuck::cast_slice(nbr));
        if self.flow_bind.is_none() {
            let d = &self.device;
            let [p, soil, fps, tiles] = self.step_parts();
            let parts = [
                p,
                soil,
                fps,
                tiles,
                ("cells", self.cells.as_entire_binding()),
                ("nbr", self.nbr.as_entire_binding()),
                (
                    "cell_tex",
                    wgpu::BindingResource::TextureView(&self.cell_tex.1),
                ),
            ];
            let group = |p: &Pipe| bind::group_of(d, &p.layout, p.bindings, &parts);
            self.flow_bind = Some([
                group(&self.pipes.deposit),
                group(&self.pipes.relax),
                group(&self.pipes.relax_deposit),
            ]);
        }
    }

    /// Record a flow kernel's pass over the listed tiles: the deposit, or a sweep (which
    /// writes the cells in place, reading the copy a `Copy` pass made before it).
    pub(super) fn record_flow(
        &self,
        kernel: FlowKernel,
        i: &StepInputs,
        enc: &mut wgpu::CommandEncoder,
    ) {
        let g = self.flow_bind.as_ref().expect("built in prepare_flow");
        let (pipe, group, label) = match kernel {
            FlowKernel::Deposit => (&self.pipes.deposit, &g[0], "soil flow deposit"),
            FlowKernel::Relax => (&self.pipes.relax, &g[1], "soil flow relax"),
            FlowKernel::RelaxDeposit => (&self.pipes.relax_deposit, &g[2], "soil flow relax"),
        };
        let (gx, gy) = Self::groups(i.tiles.len());
        let mut pass = compute_pass(enc, label);
        pass.set_pipeline(pipe.pipeline());
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(gx, gy, 1);
    }
}

/// The flow kernels' pipelines.
#[derive(Clone, Copy, Debug)]
pub(super) enum FlowKernel {
    Deposit,
    Relax,
    RelaxDeposit,
}
