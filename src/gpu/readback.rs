//! Reading results back: mapping a buffer, the wrench staging copy, the host reduction of
//! the row partials and tiles copied back to host memory.

use super::*;

/// Map `buffer` for reading, wait, and check that the map succeeded.
pub(super) fn map_read(device: &wgpu::Device, slice: wgpu::BufferSlice<'_>) -> Result<(), Error> {
    let result: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>> = Arc::new(Mutex::new(None));
    let sink = result.clone();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        *sink.lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Gpu(e.to_string()))?;
    let got = result.lock().unwrap_or_else(|p| p.into_inner()).take();
    match got {
        Some(Ok(())) => Ok(()),
        Some(Err(e)) => Err(Error::Gpu(format!("mapping a readback buffer failed: {e}"))),
        None => Err(Error::Gpu(
            "a readback buffer was not mapped after the device went idle".into(),
        )),
    }
}

/// Wait until the device is idle (a map requested before completes).
pub(super) fn map_read_wait(device: &wgpu::Device) -> Result<(), Error> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| Error::Gpu(e.to_string()))
}

impl GpuKernels {
    /// Map the first `bytes` of readback buffer `buf`, hand its floats to `f`, unmap.
    pub(super) fn with_mapped<T>(
        &self,
        buf: &wgpu::Buffer,
        bytes: u64,
        f: impl FnOnce(&[f32]) -> T,
    ) -> Result<T, Error> {
        let slice = buf.slice(..bytes);
        map_read(&self.device, slice)?;
        self.check("reading the soil forces back")?;
        let out = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(e.to_string()))?;
            f(bytemuck::cast_slice(&view))
        };
        buf.unmap();
        Ok(out)
    }

    pub(super) fn read_staging(&mut self) -> Result<Vec<f32>, Error> {
        let out = self.with_mapped(&self.staging, WRENCH_BYTES, |w| w.to_vec())?;
        self.read_back += WRENCH_BYTES;
        Ok(out)
    }

    /// Host reduction: map the row partials and sum them in two passes
    /// ([`host_reduce::block_sums`], then the twin's `reduce`: the same sums in the same order
    /// as reduce.wgsl).
    pub(super) fn reduce_on_host(&mut self, i: &StepInputs) -> Result<Vec<f32>, Error> {
        let mut p = *i.contact_params;
        p.n_tiles = i.tiles.len() as u32;
        let out = if i.tiles.is_empty() {
            self.check("stepping the soil (contact)")?;
            vec![0.0f32; MAX_FP * NCOMP]
        } else {
            let bytes = partial_bytes(i.tiles.len());
            let source = if self.partials_mappable {
                &self.partials
            } else {
                self.partials_staging.as_ref().expect("made in upload")
            };
            let out = self.with_mapped(source, bytes, |partials| {
                crate::cpu::reduce(&p, &host_reduce::block_sums(&p, partials, i.tiles))
            })?;
            self.read_back += bytes;
            out
        };
        Ok(out)
    }

    /// Where the per-footprint sums are reduced: on the device (reduce.wgsl) or, with
    /// `host`, on the host after reading the row partials back (the default on a CPU
    /// adapter, where a storage read costs a loop over the lanes and the reduce passes
    /// cost more than copying the partials; on a GPU the 768-byte readback wins).
    pub fn set_host_reduce(&mut self, host: bool) {
        self.host_reduce = host;
    }

    /// Whether the sums are reduced on the host ([`GpuKernels::set_host_reduce`]).
    pub fn host_reduce(&self) -> bool {
        self.host_reduce
    }
}

impl GpuKernels {
    /// Copy the given slots' tiles back (in the order of `slots`); `doing` names the
    /// operation in a device error.
    pub(super) fn read_back_tiles(
        &mut self,
        slots: &[u32],
        doing: &str,
    ) -> Result<Vec<Cell>, Error> {
        let size = slots.len() as u64 * TILE_BYTES;
        if size == 0 {
            return Ok(Vec::new());
        }
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tile readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        for (k, e) in slot_runs(slots) {
            enc.copy_buffer_to_buffer(
                &self.cells,
                slots[k] as u64 * TILE_BYTES,
                &staging,
                k as u64 * TILE_BYTES,
                (e - k) as u64 * TILE_BYTES,
            );
        }
        self.queue.submit([enc.finish()]);
        let slice = staging.slice(..);
        map_read(&self.device, slice)?;
        self.check(doing)?;
        let out = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(e.to_string()))?;
            bytemuck::cast_slice::<u8, Cell>(&view).to_vec()
        };
        staging.unmap();
        self.read_back += size;
        Ok(out)
    }
}
