//! Any bytes as a saved state: refused in one line, or loaded and rendered on the CPU twin;
//! never a panic or a hang. Each input is tried as given and re-sealed (payload length and
//! CRC-32 recomputed, as a forger would), so mutations reach the checks behind the checksum.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rutgrid::output::state::{parse_state, render_state};
use rutgrid::render::MapRequest;

fn check(data: &[u8]) {
    match parse_state(data) {
        Err(e) => assert_eq!(e.lines().count(), 1, "{e}"),
        Ok(st) => {
            let req = MapRequest {
                size: Some((32, 8)),
                ..Default::default()
            };
            let _ = render_state(&st, Box::new(rutgrid::cpu::CpuKernels::default()), &req);
        }
    }
}

fuzz_target!(|data: &[u8]| {
    check(data);
    if data.len() >= 40 {
        let mut b = data.to_vec();
        let payload_len = (b.len() - 40) as u64;
        b[24..32].copy_from_slice(&payload_len.to_le_bytes());
        let crc = crc32fast::hash(&b[40..]) as u64;
        b[32..40].copy_from_slice(&crc.to_le_bytes());
        check(&b);
    }
});
