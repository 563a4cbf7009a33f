//! Animated GIFs on one palette (docs/guide.md, "Pictures: the 3-D view, the animation, the
//! plots"). The first frame, with the viridis ramp, black and white added, trains NeuQuant
//! once. That gives 255 colours, written as the GIF's global palette. Every frame maps to
//! it, and a pixel whose colour index equals the previous frame's is written as the
//! transparent index 255 over the kept frame. A mostly still frame (the whole terrain, one
//! vehicle moving across it) is then long runs of one index, which LZW packs into a few
//! bytes. Per-frame palettes (what the `image` crate writes) made every frame a full new
//! picture.

use std::collections::HashMap;
use std::io::Write;

use color_quant::NeuQuant;

/// The colours the palette learns from; index 255 is the transparent one.
const COLOURS: usize = 255;
/// The transparent index: "as the previous frame".
const SAME: u8 = 255;

/// A GIF written frame by frame, all on the palette of its first frame.
pub struct GifStream<W: Write> {
    /// The writer, until the first frame opens the encoder.
    out: Option<W>,
    enc: Option<gif::Encoder<W>>,
    quant: Option<(NeuQuant, HashMap<[u8; 3], u8>)>,
    prev: Vec<u8>,
    size: (u16, u16),
    delay_cs: u16,
}

impl<W: Write> GifStream<W> {
    /// A GIF of `w` × `h` px frames shown `delay_ms` each, looping.
    pub fn new(out: W, w: u32, h: u32, delay_ms: u32) -> Result<Self, String> {
        let side =
            |v: u32| u16::try_from(v).map_err(|_| format!("{v} px: a GIF side is at most 65535"));
        Ok(GifStream {
            out: Some(out),
            enc: None,
            quant: None,
            prev: Vec::new(),
            size: (side(w)?, side(h)?),
            delay_cs: (delay_ms / 10).max(1) as u16,
        })
    }

    /// Append one frame of RGBA pixels (alpha ignored).
    pub fn frame(&mut self, rgba: &[u8]) -> Result<(), String> {
        let (w, h) = self.size;
        let n = w as usize * h as usize;
        if rgba.len() != 4 * n {
            return Err(format!(
                "a frame of {} bytes, not {w} × {h} RGBA",
                rgba.len()
            ));
        }
        if self.quant.is_none() {
            // Train on the first frame plus the colour bar's ramp and the drawing colours,
            // so later frames' colours (deeper ruts) have their entries.
            let mut train = rgba.to_vec();
            for c in crate::render::viridis_lut() {
                let [r, g, b] = crate::render::rgb(c);
                for _ in 0..64 {
                    train.extend_from_slice(&[r, g, b, 255]);
                }
            }
            for _ in 0..4096 {
                train.extend_from_slice(&[255, 255, 255, 255, 0, 0, 0, 255]);
            }
            let nq = NeuQuant::new(10, COLOURS, &train);
            let mut palette = nq.color_map_rgb();
            palette.extend_from_slice(&[255, 0, 255]);
            let out = self.out.take().ok_or("the GIF is already closed")?;
            let mut enc = gif::Encoder::new(out, w, h, &palette).map_err(|e| e.to_string())?;
            enc.set_repeat(gif::Repeat::Infinite)
                .map_err(|e| e.to_string())?;
            self.enc = Some(enc);
            self.quant = Some((nq, HashMap::new()));
        }
        let (nq, cache) = self.quant.as_mut().expect("set above");
        let mut idx: Vec<u8> = rgba
            .chunks_exact(4)
            .map(|p| {
                let key = [p[0], p[1], p[2]];
                *cache
                    .entry(key)
                    .or_insert_with(|| nq.index_of(&[p[0], p[1], p[2], 255]) as u8)
            })
            .collect();
        let first = self.prev.is_empty();
        let keep = idx.clone();
        if !first {
            for (i, p) in idx.iter_mut().zip(&self.prev) {
                if *i == *p {
                    *i = SAME;
                }
            }
        }
        self.prev = keep;
        let mut f = gif::Frame::from_indexed_pixels(w, h, idx, (!first).then_some(SAME));
        f.delay = self.delay_cs;
        f.dispose = gif::DisposalMethod::Keep;
        self.enc
            .as_mut()
            .expect("opened with the first frame")
            .write_frame(&f)
            .map_err(|e| e.to_string())
    }

    /// Write the trailer and hand the writer back.
    pub fn finish(self) -> Result<W, String> {
        match self.enc {
            Some(e) => e.into_inner().map_err(|e| e.to_string()),
            None => Err("a GIF with no frame".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::AnimationDecoder;

    /// Three frames (a viridis ramp, then a white square moving over it) decode to the
    /// frames written, each pixel within the palette's quantisation, and a pixel that did
    /// not change reads back as it was (the transparent "as before" index over the kept
    /// frame).
    #[test]
    fn frames_round_trip_on_one_palette() {
        let (w, h) = (64u32, 32u32);
        let lut = crate::render::viridis_lut();
        let base: Vec<u8> = (0..w * h)
            .flat_map(|i| {
                let [r, g, b] = crate::render::rgb(lut[((i % w) * 255 / (w - 1)) as usize]);
                [r, g, b, 255]
            })
            .collect();
        let square = |x0: u32| {
            let mut f = base.clone();
            for y in 8..16 {
                for x in x0..x0 + 8 {
                    let k = 4 * (y * w + x) as usize;
                    f[k..k + 3].copy_from_slice(&[255, 255, 255]);
                }
            }
            f
        };
        let frames = [base.clone(), square(4), square(40)];
        let mut s = GifStream::new(Vec::new(), w, h, 100).unwrap();
        for f in &frames {
            s.frame(f).unwrap();
        }
        let bytes = s.finish().unwrap();
        let dec = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes)).unwrap();
        let got = dec.into_frames().collect_frames().unwrap();
        assert_eq!(got.len(), 3);
        for (f, want) in got.iter().zip(&frames) {
            let px = f.buffer().as_raw();
            for (a, b) in px.chunks_exact(4).zip(want.chunks_exact(4)) {
                for c in 0..3 {
                    assert!(a[c].abs_diff(b[c]) <= 12, "{a:?} against {b:?}");
                }
            }
        }
        // Where the square left, the ramp is back exactly as in the first frame.
        let (a, c) = (got[0].buffer(), got[2].buffer());
        assert_eq!(a.get_pixel(6, 10), c.get_pixel(6, 10));
        assert_eq!(c.get_pixel(44, 10).0, [255, 255, 255, 255]);
    }
}
