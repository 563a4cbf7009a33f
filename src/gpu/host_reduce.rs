//! The host's reduction of the contact kernel's row partials (on a CPU adapter, where the
//! partials are mapped in place and summing them here beats the reduce kernels).

use crate::grid::tiles::entry_mask;
use crate::grid::REDUCE_BLOCK;
use crate::grid::{DispatchParams, TILE};
use crate::wrench::{MAX_FP, NCOMP, W_MAX_ZC};

/// The block sums of `crate::cpu::reduce_blocks`, bit for bit: per block, footprint and
/// component the same rows in the same order, skipping the same rows. Why not the twin
/// itself: the twin follows the kernel, one output at a time, and so strides through the
/// partials a row (768 B) at a time for each of its 48 vec4s; here a block's rows are read
/// once, in memory order, each adding its footprints' 24 components to their sums at once,
/// which the compiler vectorises.
pub fn block_sums(p: &DispatchParams, partials: &[f32], tiles: &[[u32; 2]]) -> Vec<f32> {
    let rows = (p.n_tiles * TILE) as usize;
    let w = MAX_FP * NCOMP;
    let n_blocks = rows.div_ceil(REDUCE_BLOCK as usize);
    let n_fp = (p.n_fp as usize).min(MAX_FP);
    let mut blocks = vec![0.0f32; n_blocks * w];
    for (b, out) in blocks.chunks_exact_mut(w).enumerate() {
        let r0 = b * REDUCE_BLOCK as usize;
        let r1 = (r0 + REDUCE_BLOCK as usize).min(rows);
        for r in r0..r1 {
            let mask = entry_mask(tiles[r / TILE as usize][0]);
            let row = &partials[r * w..(r + 1) * w];
            for k in (0..n_fp).filter(|k| mask >> k & 1 == 1) {
                let o: &mut [f32; NCOMP] = (&mut out[k * NCOMP..(k + 1) * NCOMP])
                    .try_into()
                    .expect("NCOMP slots");
                let x: &[f32; NCOMP] = row[k * NCOMP..(k + 1) * NCOMP]
                    .try_into()
                    .expect("NCOMP slots");
                let m = o[W_MAX_ZC].max(x[W_MAX_ZC]);
                for q in 0..NCOMP {
                    o[q] += x[q];
                }
                o[W_MAX_ZC] = m;
            }
        }
    }
    blocks
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::tiles::tile_entry;

    /// Bit-identical to the twin on random partials (signed zeros, masks with gaps, a
    /// partial last block) and on rows the kernel left holding garbage.
    #[test]
    fn block_sums_equal_the_twin_bit_for_bit() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for (n_tiles, n_fp) in [(1u32, 1u32), (5, 2), (13, 4), (40, 4), (9, 8)] {
            let tiles: Vec<[u32; 2]> = (0..n_tiles)
                .map(|t| {
                    let mask = (next() as u32 & ((1 << n_fp) - 1)) | 1 << (next() % n_fp as u64);
                    [tile_entry(t * 3, mask | 0x80), t]
                })
                .collect();
            let n = (n_tiles * TILE) as usize * MAX_FP * NCOMP;
            let partials: Vec<f32> = (0..n)
                .map(|_| {
                    let r = next();
                    match r % 7 {
                        0 => -0.0,
                        1 => 0.0,
                        _ => ((r >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) as f32 * 1e3,
                    }
                })
                .collect();
            let p = DispatchParams {
                n_tiles,
                n_fp,
                ..bytemuck::Zeroable::zeroed()
            };
            let twin = crate::cpu::reduce_blocks(&p, &partials, &tiles);
            let host = block_sums(&p, &partials, &tiles);
            assert_eq!(twin.len(), host.len());
            for (i, (a, b)) in twin.iter().zip(&host).enumerate() {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "tiles {n_tiles}, slot {i}: {a} vs {b}"
                );
            }
        }
    }
}
