//! The drawbar rig built from the vehicle (docs/guide.md, "The rig from the vehicle"):
//! `rutgrid drawbar` on a scene without `[rig]` runs one of the vehicle's tracks, with its
//! length, width, grousers, side shear and leading end, under its share of the weight.

use crate::error::Error;
use crate::face;
use crate::params::{defaults, FootprintMode, Params, RigParams, Side, SprocketEnd, VehicleParams};

/// Whether [`with_rig`] can give the scene a rig with `track`: its refusals, made without
/// building anything (the CLI checks the scene before it says its warnings).
pub fn check(p: &Params, track: Option<&str>) -> Result<(), Error> {
    rig_track(p, track).map(drop)
}

/// The vehicle track the rig is built from (`None`: the scene's own `[rig]`), or the
/// refusal: `--track` with a `[rig]`, a track the vehicle lacks, neither table.
fn rig_track(p: &Params, track: Option<&str>) -> Result<Option<usize>, Error> {
    if p.rig.is_some() {
        if let Some(t) = track {
            let (flag, drop) =
                face::pick(("--track", "drop --track"), ("track", "leave track unset"));
            return Err(Error::Argument(format!(
                "{}: {} has a [rig]; {flag} builds the rig from a vehicle track (remove [rig], or {drop})",
                face::opt_str("track", t),
                p.source.display()
            )));
        }
        return Ok(None);
    }
    let Some(v) = &p.vehicle else {
        return Err(crate::scene::SceneError::Schema {
            path: p.source.clone(),
            key: "rig".into(),
            reason: format!(
                "missing; {} needs a [rig] table, or a [vehicle] to build the rig from one of its tracks",
                face::command("drawbar")
            ),
        }
        .into());
    };
    let driven = |side: Side| {
        drive(v, side)
            .iter()
            .any(|seg| seg[2] != 0.0 || seg[3] != 0.0)
    };
    let k = match track {
        Some(name) => v
            .tracks
            .iter()
            .position(|t| t.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = v.tracks.iter().map(|t| t.name.as_str()).collect();
                Error::Argument(format!(
                    "{}: {} has no such track; allowed {}",
                    face::opt_str("track", name),
                    p.source.display(),
                    names.join(", ")
                ))
            })?,
        None => v.tracks.iter().position(|t| driven(t.side)).unwrap_or(0),
    };
    Ok(Some(k))
}

/// The drive schedule of the vehicle's `side`.
fn drive(v: &VehicleParams, side: Side) -> &[[f32; 4]] {
    match side {
        Side::Left => &v.drive_left,
        Side::Right => &v.drive_right,
    }
}

/// The scene with its rig: `[rig]` as written, or built from the vehicle's track `track`
/// (default: the first driven track, else the first). `--track` with a `[rig]` is refused,
/// as is a scene with neither ([`check`]).
pub fn with_rig(mut p: Params, track: Option<&str>) -> Result<Params, Error> {
    let Some(k) = rig_track(&p, track)? else {
        return Ok(p);
    };
    let v = p.vehicle.as_ref().expect("rig_track found a vehicle track");
    let t = &v.tracks[k];
    let area: f32 = v.tracks.iter().map(|t| t.length_m * t.width_m).sum();
    let share = t.length_m * t.width_m / area;
    // The belt at the schedule's fastest sprocket speed, so the rig runs at the vehicle's
    // own speed; a track with no schedule takes the rig's default.
    let deg_s = drive(v, t.side)
        .iter()
        .map(|s| s[2].abs().max(s[3].abs()))
        .fold(0.0, f32::max);
    let belt = deg_s.to_radians() * t.sprocket_radius_m;
    // The rig travels towards +x: its leading end is the vehicle's front one (the idler on
    // a rear-drive track). A flat footprint has vertical ends, as the vehicle's.
    let lead = match t.sprocket {
        SprocketEnd::Rear => t.idler_radius_m,
        SprocketEnd::Front => t.sprocket_radius_m,
    };
    let wheel = if v.footprint == FootprintMode::Flat {
        0.0
    } else {
        lead
    };
    p.rig = Some(RigParams {
        length_m: t.length_m,
        width_m: t.width_m,
        load_n: v.weight_n * share,
        belt_speed_mps: if belt > 0.0 {
            belt
        } else {
            defaults::RIG_BELT_SPEED_MPS
        },
        grouser_h_m: t.grouser_h_m,
        side_shear: t.side_shear,
        wheel_radius_m: wheel,
        pitch_free: defaults::RIG_PITCH_FREE,
        settle_lengths: defaults::RIG_SETTLE_LENGTHS,
        measure_lengths: defaults::RIG_MEASURE_LENGTHS,
        from_track: Some(t.name.clone()),
        belt: v.track_system.clone().map(|ts| (ts, t.plate_pitch_m)),
    });
    Ok(p)
}
