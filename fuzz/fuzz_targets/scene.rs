//! Any bytes as a scene file: parsing and resolving either succeed or return an error whose
//! message is one line; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let path = std::path::Path::new("fuzz.toml");
    let res = rutgrid::scene::parse(&text, path, &[])
        .map_err(rutgrid::Error::from)
        .and_then(|s| rutgrid::Params::from_scene(&s));
    if let Err(e) = res {
        assert_eq!(e.to_string().lines().count(), 1, "{e}");
    }
});
