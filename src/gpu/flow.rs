//! The soil-flow dispatches: the deposit and the repose sweeps over the listed tiles, each
//! sweep reading the tiles' copy in the cell texture (flow.wgsl).

use super::*;

impl GpuKernels {
    /// The soil-flow kernels over this step's tiles ([`Kernels::flow`]).
    pub(super) fn run_flow(
        &mut self,
        i: &StepInputs,
        nbr: &[[u32; 4]],
        deposit: bool,
        iterations: u32,
    ) -> Result<(), Error> {
        if i.tiles.is_empty() {
            return Ok(());
        }
        self.upload(i, false);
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
        let g = self.flow_bind.as_ref().expect("built above");
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("soil flow"),
            });
        let (gx, gy) = Self::groups(i.tiles.len());
        // The deposit rides on the first sweep (relax's DEPOSIT variant), or runs alone
        // when there is no sweep.
        if deposit && iterations == 0 {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("soil flow deposit"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipes.deposit.pipeline);
            pass.set_bind_group(0, &g[0], &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        // Each sweep reads the listed tiles as they stood before it (their copy in the
        // cell texture) and writes the cells in place.
        for k in 0..iterations {
            self.copy_listed_cells(&mut enc);
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("soil flow relax"),
                timestamp_writes: None,
            });
            let (pipe, group) = if deposit && k == 0 {
                (&self.pipes.relax_deposit, &g[2])
            } else {
                (&self.pipes.relax, &g[1])
            };
            pass.set_pipeline(&pipe.pipeline);
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
        }
        self.queue.submit([enc.finish()]);
        self.check("moving soil (flow kernels)")
    }
}
