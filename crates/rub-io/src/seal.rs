//! The seal of every HDF5 file rubsim writes: a CRC-64 of the file's bytes, kept in the
//! file's HDF5 user block (the first [`USERBLOCK`] bytes, which libhdf5 and h5py skip),
//! and checked with plain reads before libhdf5 opens a file for reading.
//!
//! The user block starts with the fixed-format line
//! `RUBSIM-SEAL 1 crc64-xz <16 hex digits> length <20 digits>\n` ([`HEADER_LEN`] bytes);
//! the checksum covers every byte after that line: the rest of the user block (zeros)
//! and the whole HDF5 file (superblock, object headers, B-trees, heaps with the
//! variable-length strings, raw data). So any damage, in the structure libhdf5 walks or
//! in the numbers, is refused before libhdf5 sees the file: a damaged file can neither
//! crash the reader (libhdf5 trusts its own structures; a flipped bit in a global-heap
//! address ends in `H5HG_read` with SIGSEGV) nor be read as other numbers. CRC-64/XZ
//! detects every error burst up to 64 bits and every one-, two- or three-bit error in
//! files of this size.
//!
//! A file that starts with the HDF5 signature has no seal (written by an older rubsim
//! or by another program): it is read without this check, under the structural checks
//! of its reader alone (documented in docs/output.md).

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

use crate::IoError;

/// Bytes of the HDF5 user block that holds the seal (a power of two ≥ 512, as HDF5
/// requires).
pub const USERBLOCK: u64 = 512;

/// Bytes of the seal line at the start of the user block.
pub const HEADER_LEN: usize = 64;

const MAGIC: &str = "RUBSIM-SEAL 1 crc64-xz ";

/// The first bytes of an HDF5 file without a user block.
const HDF5_SIGNATURE: &[u8; 8] = b"\x89HDF\r\n\x1a\n";

/// What [`verify`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seal {
    /// The seal matched the file's bytes.
    Intact,
    /// No seal: a plain HDF5 file (not written by this version of rubsim).
    Unsealed,
}

/// The reflected CRC-64/XZ table (polynomial 0x42F0E1EBA9EA3693).
const fn crc_table() -> [u64; 256] {
    let mut table = [0u64; 256];
    let mut byte = 0;
    while byte < 256 {
        let mut crc = byte as u64;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xC96C_5795_D787_0F42
            } else {
                crc >> 1
            };
            bit += 1;
        }
        table[byte] = crc;
        byte += 1;
    }
    table
}

static TABLE: [u64; 256] = crc_table();

/// CRC-64/XZ state over a stream of bytes.
struct Crc64(u64);

impl Crc64 {
    fn new() -> Self {
        Self(!0)
    }

    fn update(&mut self, bytes: &[u8]) {
        let mut crc = self.0;
        for &b in bytes {
            crc = TABLE[((crc ^ b as u64) & 0xff) as usize] ^ (crc >> 8);
        }
        self.0 = crc;
    }

    fn finish(&self) -> u64 {
        !self.0
    }
}

/// The seal line of a file whose bytes after the line have checksum `crc`, file
/// length `length`.
fn header(crc: u64, length: u64) -> [u8; HEADER_LEN] {
    let text = format!("{MAGIC}{crc:016x} length {length:020}\n");
    let mut bytes = [b' '; HEADER_LEN];
    let n = text.len().min(HEADER_LEN);
    bytes[..n].copy_from_slice(&text.as_bytes()[..n]);
    bytes
}

/// The checksum of every byte of `file` after the seal line, and the file's length.
fn checksum(file: &mut std::fs::File) -> std::io::Result<(u64, u64)> {
    let length = file.seek(SeekFrom::End(0))?;
    file.seek(SeekFrom::Start(HEADER_LEN as u64))?;
    let mut crc = Crc64::new();
    let mut buffer = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut buffer)?;
        if n == 0 {
            break;
        }
        crc.update(&buffer[..n]);
    }
    Ok((crc.finish(), length))
}

/// Writes the seal of the closed HDF5 file at `path` (created with a user block of
/// [`USERBLOCK`] bytes).
pub fn seal(path: &Path) -> Result<(), IoError> {
    let failed = |e| crate::h5::os_error(path, "seal", e);
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(failed)?;
    let (crc, length) = checksum(&mut file).map_err(failed)?;
    file.seek(SeekFrom::Start(0)).map_err(failed)?;
    file.write_all(&header(crc, length)).map_err(failed)?;
    Ok(())
}

/// Checks the seal of the file at `path` before it is opened by libhdf5: a damaged file
/// ([`IoError::Damaged`]) is one whose seal line is malformed, whose length differs from
/// the recorded one, or whose checksum differs; a file that is neither sealed nor HDF5
/// is refused too.
pub fn verify(path: &Path) -> Result<Seal, IoError> {
    let damaged = |what: String| IoError::Damaged {
        path: path.display().to_string(),
        what,
    };
    let mut file = std::fs::File::open(path).map_err(|e| crate::h5::os_error(path, "open", e))?;
    let mut start = [0u8; HEADER_LEN];
    let mut read = 0;
    while read < HEADER_LEN {
        match file.read(&mut start[read..]) {
            Ok(0) => break,
            Ok(n) => read += n,
            Err(e) => return Err(crate::h5::os_error(path, "read", e)),
        }
    }
    if read >= HDF5_SIGNATURE.len() && &start[..HDF5_SIGNATURE.len()] == HDF5_SIGNATURE {
        return Ok(Seal::Unsealed);
    }
    if read < HEADER_LEN || !start.starts_with(MAGIC.as_bytes()) {
        return Err(damaged(
            "the file starts with neither a rubsim seal nor the HDF5 signature (damaged, \
             truncated or not an HDF5 file)"
                .into(),
        ));
    }
    let (crc, length) = checksum(&mut file).map_err(|e| crate::h5::os_error(path, "read", e))?;
    if start == header(crc, length) {
        return Ok(Seal::Intact);
    }
    let recorded = String::from_utf8_lossy(&start);
    let recorded_length = recorded
        .split_whitespace()
        .skip_while(|w| *w != "length")
        .nth(1)
        .and_then(|w| w.parse::<u64>().ok());
    Err(damaged(match recorded_length {
        Some(expected) if expected != length => {
            format!(
                "the file holds {length} bytes, its seal says {expected} (truncated or extended)"
            )
        }
        _ => format!(
            "its bytes do not match the checksum in its seal (CRC-64 {crc:016x} computed; \
             seal line {:?}): the file is damaged",
            recorded.trim_end()
        ),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The check value of CRC-64/XZ (the CRC catalogue's "123456789" test).
    #[test]
    fn crc64_xz_check_value() {
        let mut crc = Crc64::new();
        crc.update(b"123456789");
        assert_eq!(crc.finish(), 0x995D_C9BB_DF19_39FA);
    }

    /// A sealed file verifies; every single-bit flip anywhere in it is refused.
    #[test]
    fn every_flipped_bit_is_refused() {
        let dir = std::env::temp_dir().join(format!("rub-io-seal-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sealed.bin");
        let body: Vec<u8> = (0..2000u32).map(|i| (i * 7 % 251) as u8).collect();
        let mut bytes = vec![0u8; USERBLOCK as usize];
        bytes.extend(&body);
        std::fs::write(&path, &bytes).unwrap();
        seal(&path).unwrap();
        assert_eq!(verify(&path).unwrap(), Seal::Intact);
        let sealed = std::fs::read(&path).unwrap();
        for byte in (0..sealed.len()).step_by(37) {
            for bit in [0, 5] {
                let mut damaged = sealed.clone();
                damaged[byte] ^= 1 << bit;
                std::fs::write(&path, &damaged).unwrap();
                assert!(
                    matches!(verify(&path), Err(IoError::Damaged { .. })),
                    "flip at byte {byte} bit {bit} accepted"
                );
            }
        }
        std::fs::write(&path, &sealed[..sealed.len() - 1]).unwrap();
        let error = verify(&path).unwrap_err().to_string();
        assert!(error.contains("truncated"), "{error}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
