//! The radar spoke batches of `radar_spokes`: spokes as received, deflated, exactly decodable.

use crate::core::sensors::{Spoke, UtcTime};

/// Spokes stored in one `radar_spokes` row at most: an eighth of a 2048-spoke revolution, enough
/// for deflate to find the echoes a spoke shares with its neighbours.
pub const SPOKES_PER_BATCH: usize = 256;
/// A batch is written once its first spoke is this old, whatever its size.
pub const BATCH_SPAN_S: f64 = 0.5;

/// Encodes spokes (times relative to the first) and deflates them, exactly as received: at 4 bits
/// when every sample is a multiple of 17 (a Navico radar's and the simulator's), else at 8.
pub fn encode_spoke_batch(spokes: &[Spoke]) -> Vec<u8> {
    use std::io::Write;
    let t0 = spokes.first().map_or(0, |s| s.time.0);
    let mut raw = Vec::with_capacity(spokes.len() * 600);
    for s in spokes {
        raw.extend_from_slice(&((s.time.0 - t0) as u32).to_le_bytes());
        raw.extend_from_slice(&s.spokes_per_rev.to_le_bytes());
        raw.extend_from_slice(&s.angle_rel_bow.to_le_bytes());
        raw.extend_from_slice(&s.heading_deg.unwrap_or(f32::NAN).to_bits().to_le_bytes());
        raw.extend_from_slice(&s.range_m.to_bits().to_le_bytes());
        raw.extend_from_slice(&(s.samples.len() as u16).to_le_bytes());
        // 4-bit echoes arrive scaled to 0…255 in steps of 17: keep them at 4 bits.
        let four_bit = s.samples.iter().all(|v| v % 17 == 0);
        raw.push(if four_bit { 4 } else { 8 });
        if four_bit {
            let nibble = |v: u8| v / 17;
            for pair in s.samples.chunks(2) {
                let lo = nibble(pair[0]);
                let hi = pair.get(1).map_or(0, |&v| nibble(v));
                raw.push(lo | (hi << 4));
            }
        } else {
            raw.extend_from_slice(&s.samples);
        }
    }
    let mut z = flate2::write::DeflateEncoder::new(Vec::with_capacity(raw.len() / 4), flate2::Compression::default());
    z.write_all(&raw).and_then(|_| z.finish()).expect("deflate into memory")
}

/// Inverse of [`encode_spoke_batch`]; says what is wrong with a damaged blob.
pub fn decode_spoke_batch(t0: UtcTime, blob: &[u8]) -> Result<Vec<Spoke>, String> {
    use std::io::Read;
    let mut raw = Vec::new();
    flate2::read::DeflateDecoder::new(blob)
        .take(64 << 20)
        .read_to_end(&mut raw)
        .map_err(|e| format!("spoke batch does not inflate: {e}"))?;
    let mut out = Vec::new();
    let mut i = 0usize;
    let take = |i: &mut usize, n: usize| -> Result<&[u8], String> {
        let s = raw.get(*i..*i + n).ok_or_else(|| format!("spoke batch cut short at byte {}", *i))?;
        *i += n;
        Ok(s)
    };
    while i < raw.len() {
        let dt = u32::from_le_bytes(take(&mut i, 4)?.try_into().unwrap_or_default());
        let per_rev = u16::from_le_bytes(take(&mut i, 2)?.try_into().unwrap_or_default());
        let angle = u16::from_le_bytes(take(&mut i, 2)?.try_into().unwrap_or_default());
        let heading = f32::from_bits(u32::from_le_bytes(take(&mut i, 4)?.try_into().unwrap_or_default()));
        let range_m = f32::from_bits(u32::from_le_bytes(take(&mut i, 4)?.try_into().unwrap_or_default()));
        let n = u16::from_le_bytes(take(&mut i, 2)?.try_into().unwrap_or_default()) as usize;
        let depth = take(&mut i, 1)?[0];
        let samples = match depth {
            4 => {
                let packed = take(&mut i, n.div_ceil(2))?;
                let mut v = Vec::with_capacity(n);
                for b in packed {
                    v.push((b & 15) * 17);
                    v.push((b >> 4) * 17);
                }
                v.truncate(n);
                v
            }
            8 => take(&mut i, n)?.to_vec(),
            d => return Err(format!("spoke batch: sample depth {d}, expected 4 or 8")),
        };
        if per_rev == 0 || angle >= per_rev {
            return Err(format!("spoke batch: angle {angle} of {per_rev} per revolution"));
        }
        out.push(Spoke {
            time: UtcTime(t0.0 + dt as i64),
            spokes_per_rev: per_rev,
            angle_rel_bow: angle,
            heading_deg: (!heading.is_nan()).then_some(heading),
            range_m,
            samples,
        });
    }
    Ok(out)
}
