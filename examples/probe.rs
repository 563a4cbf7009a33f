fn main() {
    let ctx = rutgrid::adapter::open(rutgrid::adapter::AdapterChoice::Auto).unwrap();
    let l = ctx.device.limits();
    println!("max_storage_buffer_binding_size {} max_buffer_size {} max_compute_workgroup_storage_size {} max_storage_buffers_per_shader_stage {}", l.max_storage_buffer_binding_size, l.max_buffer_size, l.max_compute_workgroup_storage_size, l.max_storage_buffers_per_shader_stage);
}
