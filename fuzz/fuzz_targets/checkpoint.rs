//! Checkpoints: any JSON is either a checkpoint whose optimizer passes its consistency checks —
//! and then asking it for a generation works — or an error; never a panic or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;
use optim::Optimizer;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new("checkpoint.json");
    let Ok(ck) = optim::Checkpoint::<optim::AnyOptimizer>::from_json(text, path) else {
        return;
    };
    let mut opt = ck.optimizer;
    if opt.validate().is_ok() && opt.bounds().dim() <= 64 {
        let points = opt.ask();
        assert!(!points.is_empty());
        let dim = opt.bounds().dim();
        assert!(points.iter().all(|p| p.len() == dim));
    }
});
