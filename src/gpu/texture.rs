//! The contact kernel's cell texture: a copy of the listed tiles' cells, packed into rows
//! of `TEX_TILES_PER_ROW` tiles, refreshed before each contact and flow sweep.

use super::*;

/// The contact kernel's cell texture for `tiles` listed tiles (at least one row).
pub(super) fn cell_texture(
    device: &wgpu::Device,
    tiles: usize,
) -> (wgpu::Texture, wgpu::TextureView) {
    let rows = tiles
        .clamp(1, max_texture_tiles(device))
        .div_ceil(TEX_TILES_PER_ROW as usize);
    let tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("cell copy"),
        size: wgpu::Extent3d {
            width: TEX_TILES_PER_ROW * TEX_TILE_TEXELS,
            height: rows as u32,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let view = tex.create_view(&Default::default());
    (tex, view)
}

/// Texels of one tile in the cell texture (three rgba32float per 48-byte cell).
pub(super) const TEX_TILE_TEXELS: u32 = 3 * TILE_CELLS;

/// Bytes of one stored tile in the cell buffer.
pub(super) const TILE_BYTES: u64 = (TILE_CELLS as usize * std::mem::size_of::<Cell>()) as u64;

/// The most tiles one contact dispatch reads: the cell texture's largest height in rows.
pub(super) fn max_texture_tiles(device: &wgpu::Device) -> usize {
    device.limits().max_texture_dimension_2d as usize * TEX_TILES_PER_ROW as usize
}

/// The runs of consecutive slots in `slots`, as index ranges `(start, end)`: each run goes
/// up or comes down in one copy.
pub(super) fn slot_runs(slots: &[u32]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut k = 0;
    while k < slots.len() {
        let mut e = k + 1;
        while e < slots.len() && slots[e] == slots[e - 1] + 1 {
            e += 1;
        }
        runs.push((k, e));
        k = e;
    }
    runs
}

/// One buffer-to-texture copy of the cell texture's fill: texture places `first..` (the
/// tile at place k lands at texels `(k % TEX_TILES_PER_ROW) · TEX_TILE_TEXELS` of row
/// `k / TEX_TILES_PER_ROW`), `tiles_wide` tiles of each of `rows` rows, read from
/// consecutive slots from `slot` on (the buffer holds a row's tiles at the same stride).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TexturePiece {
    /// Texture place of its first tile.
    pub first: usize,
    /// Tiles per row.
    pub tiles_wide: usize,
    /// Rows.
    pub rows: usize,
    /// Storage slot of its first tile.
    pub slot: u32,
}

/// The copies that fill the cell texture when place k holds the tile stored in `slots[k]`
/// (sorted by [`texture_places`], so runs are long): per
/// run of consecutive slots, one per partial row at its ends and one for the whole rows
/// between.
pub fn texture_pieces(slots: &[u32]) -> Vec<TexturePiece> {
    let per_row = TEX_TILES_PER_ROW as usize;
    let mut out = Vec::new();
    for (mut k, e) in slot_runs(slots) {
        if k % per_row != 0 {
            let end = e.min(k.next_multiple_of(per_row));
            out.push(TexturePiece {
                first: k,
                tiles_wide: end - k,
                rows: 1,
                slot: slots[k],
            });
            k = end;
        }
        let rows = (e - k) / per_row;
        if rows > 0 {
            out.push(TexturePiece {
                first: k,
                tiles_wide: per_row,
                rows,
                slot: slots[k],
            });
            k += rows * per_row;
        }
        if k < e {
            out.push(TexturePiece {
                first: k,
                tiles_wide: e - k,
                rows: 1,
                slot: slots[k],
            });
        }
    }
    out
}

impl GpuKernels {
    /// Copy the listed tiles' cells into the contact kernel's texture, each to its place
    /// ([`texture_places`], [`texture_pieces`]).
    pub(super) fn copy_listed_cells(&self, enc: &mut wgpu::CommandEncoder) {
        for p in &self.pieces {
            enc.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.cells,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: p.slot as u64 * TILE_BYTES,
                        bytes_per_row: Some((TEX_TILES_PER_ROW as u64 * TILE_BYTES) as u32),
                        rows_per_image: None,
                    },
                },
                wgpu::TexelCopyTextureInfo {
                    texture: &self.cell_tex.0,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: (p.first % TEX_TILES_PER_ROW as usize) as u32 * TEX_TILE_TEXELS,
                        y: (p.first / TEX_TILES_PER_ROW as usize) as u32,
                        z: 0,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: p.tiles_wide as u32 * TEX_TILE_TEXELS,
                    height: p.rows as u32,
                    depth_or_array_layers: 1,
                },
            );
        }
    }
}

#[cfg(test)]
mod texture_tests {
    use super::*;

    /// The packed uniforms and lists lie at 256-byte offsets, in order, without overlap.
    #[test]
    pub(super) fn packed_uploads_are_aligned_and_disjoint() {
        let u = [
            (Uniforms::CONTACT, Uniforms::PARAMS_BYTES),
            (Uniforms::COMMIT, Uniforms::PARAMS_BYTES),
            (Uniforms::SOIL, Uniforms::SOIL_BYTES),
            (Uniforms::FPS, Uniforms::FPS_BYTES),
            (Uniforms::GROUPS, Uniforms::GROUPS_BYTES),
            (Uniforms::BELT, Uniforms::BELT_BYTES),
        ];
        for w in u.windows(2) {
            assert_eq!(w[1].0 % 256, 0);
            assert!(w[0].0 + w[0].1 <= w[1].0, "{w:?}");
        }
        assert_eq!(
            Uniforms::BYTES as u64,
            Uniforms::BELT + Uniforms::BELT_BYTES
        );
        for (t, c) in [(1, 1), (64, 1), (65, 300), (1024, 7)] {
            let l = Lists::new(t, c);
            assert_eq!((l.order % 256, l.commit % 256), (0, 0));
            assert!(l.tiles_bytes <= l.order && l.order + l.tiles_bytes <= l.commit);
            assert_eq!(
                (l.tiles_bytes, l.commit_bytes),
                (t as u64 * 8, c as u64 * 8)
            );
            assert_eq!(l.bytes(), l.commit + l.commit_bytes);
        }
    }

    /// Every listed tile is copied once, from its own slot, to its own texels.
    #[test]
    pub(super) fn pieces_copy_each_listed_tile_from_its_slot() {
        let per_row = TEX_TILES_PER_ROW as usize;
        let cases: Vec<Vec<u32>> = vec![
            (0..95).collect(),
            (7..40)
                .chain(100..103)
                .chain([5, 9, 10, 11])
                .chain(200..231)
                .collect(),
            vec![3],
            (0..60).map(|k| k * 2).collect(),
        ];
        for slots in cases {
            let mut seen = vec![0; slots.len()];
            let pieces = texture_pieces(&slots);
            for p in &pieces {
                assert!(
                    p.first % per_row + p.tiles_wide <= per_row,
                    "{p:?} overruns its row"
                );
                assert!(p.rows == 1 || (p.first % per_row == 0 && p.tiles_wide == per_row));
                for r in 0..p.rows {
                    for c in 0..p.tiles_wide {
                        let k = p.first + r * per_row + c;
                        let from = p.slot + (r * per_row + c) as u32;
                        assert_eq!(from, slots[k], "list position {k}");
                        seen[k] += 1;
                    }
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{seen:?}");
            // A run of consecutive slots costs at most three copies.
            assert!(pieces.len() <= 3 * slot_runs(&slots).len());
        }
    }
}
