//! Gait files: any text either parses into a walk whose targets are finite at every time, or is
//! refused with an error; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(file) = gait::GaitFile::from_json(text) {
        let walk = file.gait();
        for k in 0..40 {
            let t = k as f64 * 0.137;
            assert!(
                walk.targets(t).iter().all(|q| q.is_finite()),
                "non-finite target at {t}"
            );
        }
        // What is accepted writes back to a file that reads the same.
        let again = gait::GaitFile::from_json(&file.to_json().to_string()).expect("round trip");
        assert_eq!(again.params, file.params);
    }
});
