//! Finding the next good record after a damaged one.
//!
//! A capture damaged in the middle (a bad sector, a bit flipped in a copy, two files joined
//! badly) has one record header that makes no sense: a length of gigabytes, a block type no
//! writer uses. Without a way back into step, everything after it would be lost. Both formats
//! let a reader find its place again:
//! - a legacy pcap record header is 16 bytes (24 in the "modified" format): seconds,
//!   fraction, captured length, original length. One is taken as plausible when the fraction
//!   is under a second and the captured length is between 1 byte and the snapshot length (at
//!   least 64 KiB) and not over the original ([`plausible_legacy`]; every record read is held
//!   to it, so that a length damaged to a smaller wrong value is caught at the next header);
//! - a pcapng block starts with its type and total length and ends with the length again, so a
//!   block of a known type whose two lengths agree is taken as whole.
//!
//! Either way a candidate counts only when the record after it also looks whole (or the file
//! ends there), so that a stray match inside a packet's bytes is not taken. Times are not
//! used: a recorder whose clock is set during the capture (1970 to today at the first NTP
//! answer) is normal. This is what `pcapfix` and Wireshark's recovery do; nothing here depends
//! on the packets' contents.

/// The largest original length believed (a TSO capture shows up to 256 KiB).
const MAX_ORIGINAL_BYTES: u32 = 1 << 24;

/// What a capture's records look like, as its header says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Format {
    Legacy {
        big_endian: bool,
        /// Units of the fraction per second.
        fraction_per_s: u32,
        snaplen: u32,
        /// The "modified" pcap format's 24-byte record headers.
        modified: bool,
    },
    Ng {
        big_endian: bool,
    },
}

/// Where the search stands in the reader's buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Search {
    /// A whole record starts at this offset.
    Found(usize),
    /// Nothing before `from` can start a record; `needed` bytes from there decide.
    More { from: usize, needed: usize },
    /// No record starts anywhere in the data, and no more data comes.
    NotFound,
}

/// pcapng block types that writers use: section header, interface description, packet, simple
/// packet, name resolution, interface statistics, enhanced packet, systemd journal, decryption
/// secrets, custom (both), Apple's process information.
const NG_BLOCK_TYPES: [u32; 12] = [0x0A0D_0D0A, 1, 2, 3, 4, 5, 6, 9, 10, 0x0BAD, 0x4000_0BAD, 0x8000_0001];

/// The largest record taken as whole (the reader's own limit).
const MAX_RECORD: usize = super::MAX_RECORD_BYTES;

impl Format {
    fn u32_at(&self, data: &[u8], at: usize) -> Option<u32> {
        let b: [u8; 4] = data.get(at..at + 4)?.try_into().ok()?;
        let big = match self {
            Format::Legacy { big_endian, .. } | Format::Ng { big_endian } => *big_endian,
        };
        Some(if big { u32::from_be_bytes(b) } else { u32::from_le_bytes(b) })
    }

    /// Bytes a header needs to be judged.
    fn header_len(&self) -> usize {
        match self {
            Format::Legacy { modified: true, .. } => 24,
            Format::Legacy { .. } => 16,
            Format::Ng { .. } => 8,
        }
    }

    /// The whole record's length when `data` starts with a plausible header.
    fn record_len(&self, data: &[u8]) -> Option<usize> {
        match *self {
            Format::Legacy { fraction_per_s, snaplen, .. } => {
                let (fraction, captured, original) = (self.u32_at(data, 4)?, self.u32_at(data, 8)?, self.u32_at(data, 12)?);
                plausible_legacy(fraction, captured, original, fraction_per_s, snaplen).then_some(self.header_len() + captured as usize)
            }
            Format::Ng { .. } => {
                let (kind, len) = (self.u32_at(data, 0)?, self.u32_at(data, 4)? as usize);
                (NG_BLOCK_TYPES.contains(&kind) && len >= 12 && len % 4 == 0 && len <= MAX_RECORD).then_some(len)
            }
        }
    }

    /// Whether `record` (one record's bytes, as long as its header says) ends as it must.
    fn ends_whole(&self, record: &[u8]) -> bool {
        match self {
            Format::Legacy { .. } => true,
            Format::Ng { .. } => self.u32_at(record, record.len().wrapping_sub(4)) == Some(record.len() as u32),
        }
    }
}

/// Whether a legacy record header's fraction of a second, captured and original lengths make
/// sense for a capture of this resolution and snapshot length.
pub(super) fn plausible_legacy(fraction: u32, captured: u32, original: u32, fraction_per_s: u32, snaplen: u32) -> bool {
    fraction < fraction_per_s && captured > 0 && captured <= snaplen.max(1 << 16) && captured <= original && original <= MAX_ORIGINAL_BYTES
}

/// The first offset at or after `from` in `data` where a whole record starts, followed by
/// another plausible header (or by the end of the file, when `exhausted`).
pub(super) fn next_record(data: &[u8], from: usize, format: &Format, exhausted: bool) -> Search {
    let header = format.header_len();
    let mut at = from;
    while at + header <= data.len() {
        if let Some(len) = format.record_len(&data[at..]) {
            let next = at + len;
            if next + header <= data.len() {
                if format.ends_whole(&data[at..next]) && format.record_len(&data[next..]).is_some() {
                    return Search::Found(at);
                }
            } else if exhausted {
                if next == data.len() && format.ends_whole(&data[at..next]) {
                    return Search::Found(at);
                }
            } else {
                return Search::More {
                    from: at,
                    needed: len + header,
                };
            }
        }
        at += 1;
    }
    if exhausted {
        Search::NotFound
    } else {
        Search::More { from: at, needed: header }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEGACY: Format = Format::Legacy {
        big_endian: false,
        fraction_per_s: 1_000_000,
        snaplen: 65_535,
        modified: false,
    };

    fn record(seconds: u32, payload: &[u8]) -> Vec<u8> {
        let mut r = Vec::new();
        for v in [seconds, 5, payload.len() as u32, payload.len() as u32] {
            r.extend_from_slice(&v.to_le_bytes());
        }
        r.extend_from_slice(payload);
        r
    }

    #[test]
    fn the_next_whole_legacy_record_is_found_past_garbage() {
        let mut data = vec![0xff; 37];
        let at = data.len();
        data.extend(record(1_700_000_001, &[7; 60]));
        data.extend(record(1_700_000_002, &[8; 60]));
        assert_eq!(next_record(&data, 1, &LEGACY, true), Search::Found(at));
    }

    #[test]
    fn a_header_longer_than_the_snapshot_or_its_original_is_not_taken() {
        let mut long = record(1_700_000_001, &vec![0; 70_000]);
        long.extend(record(1_700_000_002, &[8; 60]));
        assert_eq!(next_record(&long, 0, &LEGACY, true), Search::Found(70_016), "the long one is skipped");
        let mut cut = record(1_700_000_001, &[7; 60]);
        cut[12..16].copy_from_slice(&59u32.to_le_bytes());
        cut.extend(record(1_700_000_002, &[8; 60]));
        assert_eq!(next_record(&cut, 0, &LEGACY, true), Search::Found(76), "captured over original");
    }

    #[test]
    fn a_candidate_past_the_buffer_asks_for_more_and_the_last_record_of_a_file_is_taken() {
        let data = record(1_700_000_001, &[7; 60]);
        assert_eq!(next_record(&data[..40], 0, &LEGACY, false), Search::More { from: 0, needed: 92 });
        assert_eq!(next_record(&data, 0, &LEGACY, true), Search::Found(0));
    }

    #[test]
    fn a_pcapng_block_needs_its_two_lengths_to_agree() {
        let ng = Format::Ng { big_endian: false };
        let block = |kind: u32, len: u32, tail: u32| {
            let mut b = kind.to_le_bytes().to_vec();
            b.extend_from_slice(&len.to_le_bytes());
            b.resize(len as usize - 4, 0);
            b.extend_from_slice(&tail.to_le_bytes());
            b
        };
        let mut data = block(6, 32, 28);
        let good = data.len();
        data.extend(block(6, 32, 32));
        data.extend(block(6, 32, 32));
        assert_eq!(next_record(&data, 0, &ng, true), Search::Found(good));
    }

    proptest::proptest! {
        #[test]
        fn any_bytes_never_panic(data in proptest::collection::vec(proptest::num::u8::ANY, 0..600), from in 0usize..700) {
            for format in [LEGACY, Format::Ng { big_endian: true }] {
                match next_record(&data, from, &format, true) {
                    Search::Found(at) => proptest::prop_assert!(at >= from && at < data.len()),
                    Search::More { .. } => proptest::prop_assert!(false, "no more data comes"),
                    Search::NotFound => {}
                }
            }
        }
    }
}
