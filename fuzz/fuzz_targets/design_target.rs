//! Fuzzes the two JSON/TOML input files of the CLI, parse and validation only (no mesh is
//! built and nothing is solved):
//!
//! - the design file of `kiri-design simulate --design FILE` (and `design --compare`):
//!   [`Design::parse`] — serde_json into `Design` (unknown keys rejected at every level),
//!   then `validate()` (mesh edge, solver settings, radius, λ, layers, pattern gap);
//! - the pipeline file of `kiri-design pipeline FILE`: [`Pipeline::parse`], as JSON and as
//!   TOML — the file, its `defaults` and each `targets` entry against the schema.
//!
//! Any bytes must give a value or an error, never a panic.
#![no_main]

use kiri_optimize::pipeline_spec::Pipeline;
use kiri_shell::design::Design;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The CLI reads both files with `read_to_string`: non-UTF-8 is an error before parsing.
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(d) = Design::parse(text, "fuzz.json") {
        // What `simulate` asks of a valid design before meshing it.
        let _ = (d.param(), d.param_rest(), d.narrowest_gap_mm(), d.mesh());
    }
    let _ = Pipeline::parse(text, "fuzz.json", false);
    let _ = Pipeline::parse(text, "fuzz.toml", true);
});
