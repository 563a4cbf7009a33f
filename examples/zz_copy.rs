use std::time::Instant;
fn main() {
    let g = rutgrid::adapter::open(rutgrid::adapter::AdapterChoice::Auto).unwrap();
    let d = &g.device;
    let n = 240u32;
    let buf = d.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 2000 * 12288,
        usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let tex = d.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: 768,
            height: 256,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    for contiguous in [true, false] {
        let mut best = f64::MAX;
        for _ in 0..30 {
            let t = Instant::now();
            let mut enc = d.create_command_encoder(&Default::default());
            if contiguous {
                enc.copy_buffer_to_texture(
                    wgpu::TexelCopyBufferInfo {
                        buffer: &buf,
                        layout: wgpu::TexelCopyBufferLayout {
                            offset: 0,
                            bytes_per_row: Some(12288),
                            rows_per_image: None,
                        },
                    },
                    wgpu::TexelCopyTextureInfo {
                        texture: &tex,
                        mip_level: 0,
                        origin: wgpu::Origin3d::ZERO,
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::Extent3d {
                        width: 768,
                        height: n,
                        depth_or_array_layers: 1,
                    },
                );
            } else {
                for k in 0..n {
                    let slot = (k * 7) % 2000;
                    enc.copy_buffer_to_texture(
                        wgpu::TexelCopyBufferInfo {
                            buffer: &buf,
                            layout: wgpu::TexelCopyBufferLayout {
                                offset: slot as u64 * 12288,
                                bytes_per_row: Some(12288),
                                rows_per_image: None,
                            },
                        },
                        wgpu::TexelCopyTextureInfo {
                            texture: &tex,
                            mip_level: 0,
                            origin: wgpu::Origin3d { x: 0, y: k, z: 0 },
                            aspect: wgpu::TextureAspect::All,
                        },
                        wgpu::Extent3d {
                            width: 768,
                            height: 1,
                            depth_or_array_layers: 1,
                        },
                    );
                }
            }
            g.queue.submit([enc.finish()]);
            d.poll(wgpu::PollType::wait_indefinitely()).unwrap();
            best = best.min(t.elapsed().as_secs_f64());
        }
        println!("contiguous {contiguous}: {:.3} ms", best * 1e3);
    }
    // empty submit baseline
    let mut best = f64::MAX;
    for _ in 0..30 {
        let t = Instant::now();
        let enc = d.create_command_encoder(&Default::default());
        g.queue.submit([enc.finish()]);
        d.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("empty: {:.3} ms", best * 1e3);
}
