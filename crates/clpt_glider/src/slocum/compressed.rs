//! The compressed forms (`.dcd`, `.scd`, `.tcd`, `.ecd`, `.mcd`, `.ncd`, and
//! `.ccc` caches): a run of chunks, each a 2-byte big-endian length followed
//! by that many bytes of one LZ4 *block* (no LZ4 frame header); the blocks'
//! outputs, in order, are the plain file.

use crate::error::GliderError;

/// Most bytes one chunk decompresses to. The glider writes chunks of at most
/// 32 KiB of plain data; twice that leaves room without trusting the file.
const MAX_CHUNK_OUT: usize = 64 * 1024;
/// Most plain bytes a compressed file may decompress to (a full `.dbd` of a
/// long segment is a few MB).
const MAX_PLAIN_BYTES: usize = 512 * 1024 * 1024;

/// Decompresses a whole compressed file; `name` is used in messages.
pub fn decompress(name: &str, bytes: &[u8]) -> Result<Vec<u8>, GliderError> {
    if bytes.is_empty() {
        return Err(GliderError::file(name, "the file is empty"));
    }
    let mut out = Vec::with_capacity(bytes.len().saturating_mul(4).min(MAX_PLAIN_BYTES));
    let mut buf = vec![0u8; MAX_CHUNK_OUT];
    let mut at = 0usize;
    let mut chunk = 0usize;
    while at < bytes.len() {
        chunk += 1;
        let Some(len) = bytes
            .get(at..at + 2)
            .map(|b| usize::from(u16::from_be_bytes([b[0], b[1]])))
        else {
            return Err(GliderError::file(
                name,
                format!("compressed chunk {chunk} at byte {at}: its 2-byte length is cut off (truncated file?)"),
            ));
        };
        let body = bytes.get(at + 2..at + 2 + len).ok_or_else(|| {
            GliderError::file(
                name,
                format!(
                    "compressed chunk {chunk} at byte {at} says {len} bytes but only {} remain (truncated file?)",
                    bytes.len() - at - 2
                ),
            )
        })?;
        let n = lz4_flex::block::decompress_into(body, &mut buf).map_err(|e| {
            GliderError::file(
                name,
                format!("compressed chunk {chunk} at byte {at} is not a valid LZ4 block ({e}): corrupted file?"),
            )
        })?;
        if out.len() + n > MAX_PLAIN_BYTES {
            return Err(GliderError::file(
                name,
                format!("decompresses to more than {} MiB", MAX_PLAIN_BYTES >> 20),
            ));
        }
        out.extend_from_slice(&buf[..n]);
        at += 2 + len;
    }
    Ok(out)
}

/// The plain bytes of the first chunk, when `bytes` start with a valid compressed chunk.
pub fn first_chunk(bytes: &[u8]) -> Option<Vec<u8>> {
    let len = usize::from(u16::from_be_bytes([*bytes.first()?, *bytes.get(1)?]));
    let body = bytes.get(2..2 + len)?;
    lz4_flex::block::decompress(body, MAX_CHUNK_OUT).ok()
}
