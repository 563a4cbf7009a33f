//! FMI 2.0 co-simulation (`rutgrid fmu`): the soil under another tool's vehicle as an FMU.
//! Its bodies are the scene's `[vehicle]` tracks, built as rutgrid's own run builds them.
//! Each body's state is an input and its wrench an output. The FMU packs the scene,
//! resolved, in `resources/scene.toml`, the images it reads (a heightmap, a soil map) beside
//! it, and librutgrid (capi/) as its binary, whose `fmi2*` functions (capi/src/fmi2.rs) read
//! the variables by the value references made here.

use std::io::Write;
use std::path::Path;

use crate::error::Error;
use crate::params::Params;

/// Each body's inputs, in value-reference order: (name suffix, unit, description).
pub const INPUTS: [(&str, &str, &str); 13] = [
    ("x", "m", "centre of the lower run's bottom, world x"),
    ("y", "m", "centre, world y"),
    ("z", "m", "centre, world z"),
    ("yaw", "rad", "heading (0: forward = +x)"),
    ("pitch", "rad", "pitch, nose up > 0"),
    ("roll", "rad", "roll, left side up > 0"),
    ("vx", "m/s", "velocity of the centre, world x"),
    ("vy", "m/s", "velocity of the centre, world y"),
    ("vz", "m/s", "velocity of the centre, world z"),
    ("wx", "rad/s", "angular velocity, world x"),
    ("wy", "rad/s", "angular velocity, world y"),
    ("wz", "rad/s", "angular velocity, world z"),
    (
        "belt",
        "m/s",
        "belt speed relative to the frame, > 0 driving forward",
    ),
];

/// Each body's outputs, in value-reference order: (name suffix, unit, description).
pub const OUTPUTS: [(&str, &str, &str); 13] = [
    ("Fx", "N", "soil force on the body, world x"),
    ("Fy", "N", "soil force, world y"),
    ("Fz", "N", "soil force, world z"),
    ("Mx", "N.m", "soil moment about the body's centre, world x"),
    ("My", "N.m", "soil moment, world y"),
    ("Mz", "N.m", "soil moment, world z"),
    ("normal", "N", "normal load"),
    ("thrust", "N", "thrust along the track"),
    ("resistance", "N", "the grid's resistance along the track"),
    ("area", "m2", "loaded area"),
    (
        "sinkage_front",
        "m",
        "sinkage of the lower run's front end below the original surface",
    ),
    ("sinkage_rear", "m", "sinkage of its rear end"),
    (
        "slip",
        "1",
        "slip, (belt speed - ground speed) / belt speed",
    ),
];

/// Value references of body `k`: `BODY_STRIDE·k + i` for input `i`, and
/// `BODY_STRIDE·k + OUTPUT_BASE + j` for output `j`.
pub const BODY_STRIDE: u32 = 100;
/// Where a body's outputs start among its value references.
pub const OUTPUT_BASE: u32 = 50;

/// The FMU's model identifier, the name of its binary.
pub const MODEL_IDENTIFIER: &str = "rutgrid";

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The track names of the scene's vehicle (the FMU's bodies), or an error naming the
/// missing table.
pub fn body_names(p: &Params) -> Result<Vec<String>, Error> {
    let v = p.vehicle.as_ref().ok_or_else(|| Error::MissingBody {
        path: p.source.clone(),
        table: "vehicle",
        command: "fmu",
    })?;
    Ok(v.tracks.iter().map(|t| t.name.clone()).collect())
}

/// Whether the scene has what an FMU is made of (a vehicle's tracks); the refusal names the
/// missing table.
pub fn check(p: &Params) -> Result<(), Error> {
    body_names(p).map(drop)
}

/// A GUID for the scene: a digest of its resolved text, so one scene gives one GUID.
pub fn guid(resolved: &str) -> String {
    guid_of(&[resolved.as_bytes()])
}

/// A GUID for the FMU's resources: a digest of each in turn (the scene's text and the
/// images it reads), so another heightmap gives another GUID.
fn guid_of(parts: &[&[u8]]) -> String {
    // FNV-1a over the bytes, twice with different offsets: 128 bits in GUID form.
    let h = |seed: u64| {
        parts.iter().flat_map(|p| p.iter()).fold(seed, |a, &b| {
            (a ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (a, b) = (h(0xcbf2_9ce4_8422_2325), h(0x8422_2325_cbf2_9ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// modelDescription.xml: every body's inputs (start 0) and outputs, continuous reals.
pub fn model_description(p: &Params, guid: &str) -> Result<String, Error> {
    let names = body_names(p)?;
    let mut vars = String::new();
    let mut outputs = Vec::new();
    let mut index = 0usize;
    for (k, name) in names.iter().enumerate() {
        let base = BODY_STRIDE * k as u32;
        for (i, (suffix, unit, what)) in INPUTS.iter().enumerate() {
            index += 1;
            vars.push_str(&format!(
                "    <ScalarVariable name=\"{}.{suffix}\" valueReference=\"{}\" description=\"{} [{unit}]\" causality=\"input\" variability=\"continuous\">\n      <Real start=\"0\"/>\n    </ScalarVariable>\n",
                xml_escape(name),
                base + i as u32,
                xml_escape(what)
            ));
        }
        for (j, (suffix, unit, what)) in OUTPUTS.iter().enumerate() {
            index += 1;
            outputs.push(index);
            vars.push_str(&format!(
                "    <ScalarVariable name=\"{}.{suffix}\" valueReference=\"{}\" description=\"{} [{unit}]\" causality=\"output\" variability=\"continuous\" initial=\"calculated\">\n      <Real/>\n    </ScalarVariable>\n",
                xml_escape(name),
                base + OUTPUT_BASE + j as u32,
                xml_escape(what)
            ));
        }
    }
    let unknowns: String = outputs
        .iter()
        .map(|i| format!("      <Unknown index=\"{i}\"/>\n"))
        .collect();
    Ok(format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{guid}\" description=\"rutgrid terrain: the soil under {} tracks\" generationTool=\"rutgrid {}\" variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">\n  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" canHandleVariableCommunicationStepSize=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\"/>\n  <ModelVariables>\n{vars}  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n{unknowns}    </Outputs>\n    <InitialUnknowns>\n{unknowns}    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n",
        xml_escape(&p.name),
        names.len(),
        env!("CARGO_PKG_VERSION"),
    ))
}

/// librutgrid.so: `given`, else the one beside the running executable; an error saying how
/// to build it when there is none, or when the file is not an ELF library exporting the
/// FMU's entry points (a host would fail to load it, far from the cause).
pub fn library(given: Option<&Path>) -> Result<std::path::PathBuf, Error> {
    let path = match given {
        Some(p) => p.to_path_buf(),
        None => std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(|d| d.join("librutgrid.so")))
            .unwrap_or_else(|| "librutgrid.so".into()),
    };
    let build = "build it with `cargo build --release -p rutgrid-capi` (it lands beside the rutgrid executable)";
    if !path.is_file() {
        return Err(Error::Argument(format!(
            "--library {}: no such file; {build}",
            path.display()
        )));
    }
    let bytes = std::fs::read(&path).map_err(|e| Error::Io {
        path: path.clone(),
        source: e,
    })?;
    let entry = b"fmi2Instantiate";
    if !bytes.starts_with(b"\x7fELF") || !bytes.windows(entry.len()).any(|w| w == entry) {
        return Err(Error::Argument(format!(
            "--library {}: not librutgrid (no ELF library with fmi2Instantiate in it); {build}",
            path.display()
        )));
    }
    Ok(path)
}

/// What the FMU of scene `p` leaves out, as `warning:` lines for the command line (empty
/// when nothing): a scene's road wheels, whose belt profiles are not among an FMU's
/// variables.
pub fn warnings(p: &Params) -> String {
    if p.vehicle.as_ref().is_some_and(|v| v.track_system.is_some()) {
        "warning: vehicle.track_system: not in the FMU; its tracks press as rigid lower runs (a belt profile is not among an FMU's variables: docs/guide.md, \"The terrain as a contact partner\")\n".to_string()
    } else {
        String::new()
    }
}

/// A file the FMU carries: its name inside the FMU and its bytes.
type Packed = (String, Vec<u8>);

/// The resolved scene as the FMU holds it, with the images it reads: each of
/// `terrain.heightmap` and `soil_map.image` (absolute in the resolved scene) read and named
/// beside the scene in `resources/`, so the FMU reads its own copies wherever it is
/// unpacked. Returns the scene's text and (name in `resources/`, bytes) per image.
fn packed_scene(p: &Params) -> Result<(String, Vec<Packed>), Error> {
    let resolved = &p.provenance.resolved_toml;
    let syntax = |reason: String| Error::Io {
        path: p.source.clone(),
        source: std::io::Error::other(reason),
    };
    let mut t: toml::Table = resolved.parse().map_err(|e| syntax(format!("{e}")))?;
    let mut files = Vec::new();
    let names = ["heightmap.png", "soil_map.png"];
    for ((table, key), name) in crate::scene::IMAGE_KEYS.into_iter().zip(names) {
        let Some(toml::Value::Table(sub)) = t.get_mut(table) else {
            continue;
        };
        let Some(toml::Value::String(file)) = sub.get(key) else {
            continue;
        };
        let file = Path::new(file).to_path_buf();
        let bytes = std::fs::read(&file).map_err(|e| Error::Io {
            path: file,
            source: e,
        })?;
        sub.insert(key.into(), toml::Value::String(name.into()));
        files.push((format!("resources/{name}"), bytes));
    }
    if files.is_empty() {
        return Ok((resolved.clone(), files));
    }
    let text = toml::to_string(&t).map_err(|e| syntax(format!("{e}")))?;
    Ok((text, files))
}

/// Write the FMU of scene `p` to `out`: modelDescription.xml, the resolved scene as
/// `resources/scene.toml` with the images it reads beside it ([`packed_scene`]), and
/// `library` (librutgrid.so) as `binaries/linux64/rutgrid.so`; through a temporary file,
/// renamed when complete. Returns the number of bodies.
pub fn write(p: &Params, library: &Path, out: &Path) -> Result<usize, Error> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| Error::Io { path, source: e }
    };
    let lib = std::fs::read(library).map_err(io(library))?;
    let (scene, images) = packed_scene(p)?;
    let scene = &scene;
    let mut digest: Vec<&[u8]> = vec![scene.as_bytes()];
    digest.extend(images.iter().map(|(_, b)| b.as_slice()));
    let xml = model_description(p, &guid_of(&digest))?;
    let zip_err = |e: zip::result::ZipError| Error::Io {
        path: out.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let entries = [
        ("modelDescription.xml", xml.as_bytes(), 0o644),
        ("resources/scene.toml", scene.as_bytes(), 0o644),
        ("binaries/linux64/rutgrid.so", lib.as_slice(), 0o755),
    ];
    let images = images
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice(), 0o644));
    for (name, bytes, mode) in entries.into_iter().chain(images) {
        z.start_file(name, opts.unix_permissions(mode))
            .map_err(zip_err)?;
        z.write_all(bytes).map_err(io(out))?;
    }
    let bytes = z.finish().map_err(zip_err)?.into_inner();
    crate::output::write_atomic(out, &bytes)?;
    Ok(body_names(p)?.len())
}
