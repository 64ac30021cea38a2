//! Protocol files: any TOML either parses into a protocol that passes its range checks — and then
//! its numbers are finite and its durations bounded — or is refused; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new("fuzz.toml");
    let Ok(cfg) = study::config::parse_file::<sim::ExperimentConfig>(path, text) else {
        return;
    };
    if cfg.check().is_ok() {
        assert!(cfg.walk_s.is_finite() && cfg.walk_s > 0.0 && cfg.walk_s <= 3600.0);
        assert!(cfg.settle_s.is_finite() && cfg.settle_s >= 0.0 && cfg.settle_s <= 3600.0);
        assert!(cfg.runs >= 1);
        assert!(cfg.noise.actuator_sd.is_finite() && cfg.noise.actuator_sd >= 0.0);
        // The randomized protocol is valid too.
        assert!(cfg.randomized().check().is_ok());
    }
});
