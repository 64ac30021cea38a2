//! The league server's frames: any bytes on the wire are either a framed message whose
//! S-expressions parse (and a perception) or an error; never a panic or an allocation beyond the
//! frame limit.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut wire = data;
    if let Ok(payload) = rcss::frame::read_frame(&mut wire) {
        assert!(payload.len() <= rcss::frame::MAX_FRAME);
        let _ = rcss::sexp::parse_all(&payload);
        let _ = rcss::Perception::parse(&payload);
    }
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(all) = rcss::sexp::parse_all(text) {
            for e in &all {
                let _ = e.numbers();
            }
        }
        let _ = rcss::Perception::parse(text);
    }
});
