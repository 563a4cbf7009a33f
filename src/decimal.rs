//! Numbers as people read them: an f32 written as the f64 of its shortest decimal form.

/// An f32 as the f64 of its shortest decimal form (0.02f32 → 0.02, not 0.0199999995…),
/// for human-facing JSON and CSV.
pub fn decimal(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(x as f64)
}
