//! The league's framing: every message, both ways, is a 4-byte big-endian length, then that many
//! bytes of UTF-8 S-expression payload.

use crate::RcssError;
use std::io::{ErrorKind, Read, Write};

/// The largest payload accepted (a perception is a few kB; a length beyond this is garbage).
pub const MAX_FRAME: usize = 4 << 20;

/// Writes one framed message.
pub fn write_frame<W: Write>(w: &mut W, payload: &str) -> Result<(), RcssError> {
    let len =
        u32::try_from(payload.len()).map_err(|_| RcssError::Frame("message too long".into()))?;
    let mut buf = Vec::with_capacity(4 + payload.len());
    buf.extend_from_slice(&len.to_be_bytes());
    buf.extend_from_slice(payload.as_bytes());
    w.write_all(&buf).map_err(RcssError::from_io)?;
    w.flush().map_err(RcssError::from_io)
}

/// Reads one framed message. A closed connection, a timeout, an oversized length or a payload
/// that is not UTF-8 is an error.
pub fn read_frame<R: Read>(r: &mut R) -> Result<String, RcssError> {
    let mut len = [0u8; 4];
    read_exact(r, &mut len)?;
    let len = u32::from_be_bytes(len) as usize;
    if len > MAX_FRAME {
        return Err(RcssError::Frame(format!(
            "length prefix {len} exceeds {MAX_FRAME} bytes (not a league server?)"
        )));
    }
    let mut payload = vec![0u8; len];
    read_exact(r, &mut payload)?;
    String::from_utf8(payload).map_err(|_| RcssError::Frame("payload is not UTF-8".into()))
}

fn read_exact<R: Read>(r: &mut R, buf: &mut [u8]) -> Result<(), RcssError> {
    r.read_exact(buf).map_err(|e| match e.kind() {
        ErrorKind::UnexpectedEof => RcssError::Closed,
        _ => RcssError::from_io(e),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_round_trip_and_bad_frames_are_errors() {
        let mut buf = Vec::new();
        write_frame(&mut buf, "(syn)").unwrap();
        write_frame(&mut buf, "(beam 1 2 0)").unwrap();
        assert_eq!(&buf[..4], &[0, 0, 0, 5]);
        let mut r = &buf[..];
        assert_eq!(read_frame(&mut r).unwrap(), "(syn)");
        assert_eq!(read_frame(&mut r).unwrap(), "(beam 1 2 0)");
        assert!(matches!(read_frame(&mut r), Err(RcssError::Closed)));
        let huge = [0xffu8, 0xff, 0xff, 0xff];
        assert!(matches!(
            read_frame(&mut &huge[..]),
            Err(RcssError::Frame(_))
        ));
        let cut = [0u8, 0, 0, 9, b'(', b'a'];
        assert!(matches!(read_frame(&mut &cut[..]), Err(RcssError::Closed)));
        let bad = [0u8, 0, 0, 2, 0xff, 0xfe];
        assert!(matches!(
            read_frame(&mut &bad[..]),
            Err(RcssError::Frame(_))
        ));
    }
}
