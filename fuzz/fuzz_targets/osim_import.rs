//! Fuzz target: any bytes given to the `.osim` importer give a model or an error, never a
//! panic; an imported model is either accepted by the model checks or refused with a one-line
//! error. See ../README.md.

#![no_main]

use libfuzzer_sys::fuzz_target;
use strand_sim::Model;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match jump_osim::import::import_osim(&text, "fuzz.osim") {
        Err(e) => assert!(!e.to_string().is_empty(), "an empty import error"),
        Ok(import) => {
            if let Err(e) = Model::from_spec(import.spec) {
                let msg = e.to_string();
                assert!(!msg.is_empty() && !msg.contains('\n'), "bad message: {msg:?}");
            }
        }
    }
});
