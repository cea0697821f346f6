//! NMEA 0183 / IEC 61162-1 sentences in and out; no I/O.
//!
//! In: [`parse_line`] turns one received line into [`NmeaData`] — GNSS fixes (GGA, RMC, GLL, GNS),
//! course/speed (VTG), heading (HDT, HDG, THS), speed through water (VHW), time (ZDA), and AIS
//! (`!AIVDM`/`!AIVDO`, passed on whole for the AIS decoder). IEC 61162-450 TAG blocks
//! (`\s:GP0001,c:1700000000*hh\`) in front of a sentence are read and their time kept.
//! Most sentences are decoded by the `nmea` crate; HDG and THS, which it lacks, are decoded here.
//!
//! Out: [`Sentence`] writers for what Lookout emits (its simulator's GGA/RMC/HDT/VHW now; TTM,
//! TLL, OSD and ALF as those features land), each with its checksum.
//!
//! A bad line is an [`NmeaError`] naming the sentence and what was wrong; it never panics and
//! never stops a feed.

mod write;

pub use write::*;

use crate::core::geo::LatLon;
use thiserror::Error;

/// Why a line was not understood.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NmeaError {
    #[error("bad checksum in '{sentence}': expected {expected:02X}, got {got:02X}")]
    BadChecksum { sentence: String, expected: u8, got: u8 },
    #[error("malformed sentence '{sentence}': {reason}")]
    Malformed { sentence: String, reason: String },
    #[error("sentence type {kind} is not decoded")]
    Unsupported { kind: String },
}

/// GNSS fix quality, as GGA reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FixQuality {
    Invalid,
    Gps,
    Differential,
    Rtk,
    /// Dead reckoning (GGA quality 6, RMC/GNS mode E).
    Estimated,
    Manual,
    Simulation,
}

/// A position report from any of GGA, RMC, GLL and GNS.
#[derive(Debug, Clone, PartialEq)]
pub struct GnssFix {
    pub talker: String,
    pub sentence: &'static str,
    pub position: Option<LatLon>,
    pub quality: FixQuality,
    pub satellites: Option<u32>,
    pub hdop: Option<f32>,
    pub sog_kn: Option<f64>,
    pub cog_deg: Option<f64>,
    /// UTC time of day of the fix, seconds since midnight.
    pub time_of_day_s: Option<f64>,
    /// Date from RMC, as days since 1970-01-01.
    pub date_days: Option<i64>,
}

/// What one NMEA line said.
#[derive(Debug, Clone, PartialEq)]
pub enum NmeaData {
    Fix(GnssFix),
    CourseSpeed {
        cog_deg: Option<f64>,
        sog_kn: Option<f64>,
    },
    Heading {
        true_deg: f64,
        sentence: &'static str,
    },
    WaterSpeed {
        speed_kn: f64,
        heading_deg: Option<f64>,
    },
    /// GSV: one sentence of a cycle (`sentence` of `total`), with each satellite's PRN and
    /// C/N0 (dB-Hz; none when not tracked).
    Satellites {
        sentence: u32,
        total: u32,
        snr: Vec<(u32, Option<f64>)>,
    },
    /// ZDA: seconds since the Unix epoch.
    Time {
        unix_s: f64,
    },
    /// An AIS VDM/VDO line, whole, for the AIS decoder.
    Ais {
        line: String,
        own: bool,
    },
    /// A well-formed sentence Lookout does not use (wind, depth, …).
    Other {
        kind: String,
    },
}

/// A parsed line plus what its TAG block said.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    pub data: NmeaData,
    /// `c:` of an IEC 61162-450 / NMEA 4 TAG block: UNIX time in seconds (ms if > 10^11); or,
    /// without one, the receive time a receiver appended after the checksum.
    pub tag_unix_s: Option<f64>,
    /// `s:` source identifier of a TAG block.
    pub tag_source: Option<String>,
}

/// XOR of all characters between `$`/`!` and `*`.
pub fn checksum(body: &str) -> u8 {
    body.bytes().fold(0u8, |a, b| a ^ b)
}

fn malformed(sentence: &str, reason: impl Into<String>) -> NmeaError {
    NmeaError::Malformed {
        sentence: quoted(sentence),
        reason: reason.into(),
    }
}

/// Characters of a bad line quoted in an error: a sentence is at most 82, a TAG block adds some;
/// a line of megabytes (a binary file read as a log) must not be written out whole.
pub const QUOTED_LINE_CHARS: usize = 160;

/// The line as an error quotes it: whole, or its start and its length.
fn quoted(line: &str) -> String {
    match line.char_indices().nth(QUOTED_LINE_CHARS) {
        None => line.to_string(),
        Some((end, _)) => format!("{}… ({} bytes in all)", &line[..end], line.len()),
    }
}

/// Splits off and reads a leading TAG block.
fn split_tag_block(line: &str) -> Result<(Option<f64>, Option<String>, &str), NmeaError> {
    let Some(rest) = line.strip_prefix('\\') else {
        return Ok((None, None, line));
    };
    let end = rest.find('\\').ok_or_else(|| malformed(line, "TAG block has no closing '\\'"))?;
    let tag = &rest[..end];
    let sentence = &rest[end + 1..];
    let (fields, sum) = match tag.rsplit_once('*') {
        Some((f, s)) => (f, Some(s)),
        None => (tag, None),
    };
    if let Some(s) = sum {
        let got = u8::from_str_radix(s.trim(), 16).map_err(|_| malformed(line, "TAG block checksum is not hex"))?;
        let expected = checksum(fields);
        if got != expected {
            return Err(NmeaError::BadChecksum {
                sentence: quoted(line),
                expected,
                got,
            });
        }
    }
    let (mut time, mut source) = (None, None);
    for f in fields.split(',') {
        if let Some(v) = f.strip_prefix("c:") {
            let v: f64 = v.parse().map_err(|_| malformed(line, format!("TAG time 'c:{v}' is not a number")))?;
            time = Some(if v > 1e11 { v / 1000.0 } else { v });
        } else if let Some(v) = f.strip_prefix("s:") {
            source = Some(v.to_string());
        }
    }
    Ok((time, source, sentence))
}

/// A sentence taken apart: its address (talker and type), its fields, the sentence itself up to
/// its checksum, and the receive time a receiver appended after the checksum, if any.
struct Sentence<'a> {
    head: &'a str,
    fields: Vec<&'a str>,
    sentence: &'a str,
    trailer_unix_s: Option<f64>,
}

/// Verifies the checksum and splits the sentence.
///
/// Real-world variants, each decided on purpose:
/// - lower-case hex digits (`*5c`): accepted, the standard's letter case is not worth a lost fix;
/// - fields a receiver appends after the checksum (`*52,d-106,S9999,r14xkaa1,1264100667`: signal
///   level, slot, receiver id, UNIX time): accepted; a last field of 9–10 digits is the receive
///   time;
/// - no checksum at all: refused (IEC 61162-1 requires it, and a line cut short in transit looks
///   the same);
/// - `\r\r\n` and other doubled line ends: the caller trims them.
fn split_sentence(s: &str) -> Result<Sentence<'_>, NmeaError> {
    let body_start = s
        .strip_prefix('$')
        .or_else(|| s.strip_prefix('!'))
        .ok_or_else(|| malformed(s, "does not start with '$' or '!'"))?;
    // '*' is reserved: the first one ends the sentence (AIS armouring never uses it)
    let (body, after) = body_start
        .split_once('*')
        .ok_or_else(|| malformed(s, "no '*' before the checksum (IEC 61162-1 requires one)"))?;
    let (sum, trailer) = match after.split_once(',') {
        Some((sum, trailer)) => (sum, Some(trailer)),
        None => (after, None),
    };
    let sum = sum.trim();
    let got = (sum.len() == 2)
        .then(|| u8::from_str_radix(sum, 16).ok())
        .flatten()
        .ok_or_else(|| malformed(s, format!("checksum '{}' is not two hex digits", quoted(sum))))?;
    let expected = checksum(body);
    if got != expected {
        return Err(NmeaError::BadChecksum {
            sentence: quoted(s),
            expected,
            got,
        });
    }
    let trailer_unix_s = trailer
        .and_then(|t| t.rsplit(',').next())
        .map(str::trim)
        .filter(|t| (9..=10).contains(&t.len()) && t.bytes().all(|b| b.is_ascii_digit()))
        .and_then(|t| t.parse::<f64>().ok());
    let mut fields: Vec<&str> = body.split(',').collect();
    let head = fields.remove(0);
    if head.len() < 3 || !head.bytes().all(|b| b.is_ascii_alphanumeric()) {
        return Err(malformed(s, format!("address field '{head}' is not a talker and sentence type")));
    }
    Ok(Sentence {
        head,
        fields,
        sentence: &s[..1 + body.len() + 1 + after.len() - trailer.map_or(0, |t| t.len() + 1)],
        trailer_unix_s,
    })
}

fn opt_f64(s: &str, field: &str, sentence: &str) -> Result<Option<f64>, NmeaError> {
    if s.is_empty() {
        return Ok(None);
    }
    s.parse::<f64>()
        .map(Some)
        .map_err(|_| malformed(sentence, format!("{field} '{s}' is not a number")))
}

/// Checks a line's framing and checksums (TAG block and sentence) without decoding its fields:
/// returns the TAG block's time (UNIX seconds), if any, and the address field (talker and
/// sentence type, `GPRMC`, `AIVDM`, `PGHP`). Never panics.
pub fn sentence_address(line: &str) -> Result<(Option<f64>, &str), NmeaError> {
    let line = line.trim_end_matches(['\r', '\n']);
    if !line.is_ascii() {
        return Err(malformed(line, "contains non-ASCII bytes"));
    }
    let (tag_unix_s, _, s) = split_tag_block(line)?;
    let sentence = split_sentence(s)?;
    Ok((tag_unix_s.or(sentence.trailer_unix_s), sentence.head))
}

/// Parses one line (without its line ending). Never panics.
pub fn parse_line(line: &str) -> Result<Parsed, NmeaError> {
    let line = line.trim_end_matches(['\r', '\n']);
    if !line.is_ascii() {
        return Err(malformed(line, "contains non-ASCII bytes"));
    }
    let (tag_unix_s, tag_source, s) = split_tag_block(line)?;
    let Sentence {
        head,
        fields,
        sentence: s,
        trailer_unix_s,
    } = split_sentence(s)?;
    let tag_unix_s = tag_unix_s.or(trailer_unix_s);
    let kind = &head[head.len() - 3..];
    let data = if let Some(data) = not_talker_data(s, head, kind) {
        data
    } else {
        match kind {
            "HDG" => {
                // HDG,heading,deviation,E/W,variation,E/W — true = magnetic + deviation + variation
                let mag = opt_f64(fields.first().copied().unwrap_or(""), "magnetic heading", s)?.ok_or_else(|| malformed(s, "HDG without a heading"))?;
                let signed = |v: Option<&&str>, d: Option<&&str>, name: &str| -> Result<f64, NmeaError> {
                    let x = opt_f64(v.copied().unwrap_or(""), name, s)?.unwrap_or(0.0);
                    Ok(if d.copied() == Some("W") { -x } else { x })
                };
                let dev = signed(fields.get(1), fields.get(2), "deviation")?;
                let var = signed(fields.get(3), fields.get(4), "variation")?;
                NmeaData::Heading {
                    true_deg: crate::core::geo::wrap_360(mag + dev + var),
                    sentence: "HDG",
                }
            }
            "GSV" => {
                let n = |i: usize, what: &str| -> Result<u32, NmeaError> {
                    fields
                        .get(i)
                        .and_then(|v| v.trim().parse::<u32>().ok())
                        .ok_or_else(|| malformed(s, format!("GSV {what} is not a number")))
                };
                let (total, sentence) = (n(0, "sentence count")?, n(1, "sentence number")?);
                let mut snr = Vec::new();
                // groups of PRN, elevation, azimuth, C/N0 (a trailing signal id may follow)
                let mut i = 3;
                while i + 3 < fields.len() + 1 && i < fields.len() {
                    if let Ok(prn) = fields[i].trim().parse::<u32>() {
                        let c = fields
                            .get(i + 3)
                            .and_then(|v| v.trim().parse::<f64>().ok())
                            .filter(|v| (0.0..=99.0).contains(v));
                        snr.push((prn, c));
                    }
                    i += 4;
                }
                NmeaData::Satellites { sentence, total, snr }
            }
            "THS" => {
                let h = opt_f64(fields.first().copied().unwrap_or(""), "heading", s)?;
                let mode = fields.get(1).copied().unwrap_or("A");
                match (h, mode) {
                    (Some(h), "A" | "E" | "M" | "S") => NmeaData::Heading { true_deg: h, sentence: "THS" },
                    _ => NmeaData::Other { kind: "THS".into() },
                }
            }
            // Some talkers (the Navico network at Harlingen) drop the leading zeros of the
            // longitude and the time; the crate wants fixed widths, so GLL is read here.
            "GLL" => parse_with_crate(s, kind).or_else(|_| gll_tolerant(&fields, s))?,
            // The GoFree (Navico) MFDs write a two-digit year, which the crate refuses.
            "ZDA" => parse_with_crate(s, kind).or_else(|e| zda_tolerant(&fields).ok_or(e))?,
            _ => parse_with_crate(s, kind)?,
        }
    };
    Ok(Parsed { data, tag_unix_s, tag_source })
}

/// ZDA (`hhmmss.ss,dd,mm,yyyy,zone hours,zone minutes`) with a year of two digits (20yy; a
/// GNSS time before 1980 cannot be), or None where its time or date is not one.
fn zda_tolerant(fields: &[&str]) -> Option<NmeaData> {
    let f = |i: usize| fields.get(i).map(|v| v.trim()).unwrap_or("");
    let hms = f(0);
    let (h, m, sec) = (
        hms.get(0..2)?.parse::<u32>().ok()?,
        hms.get(2..4)?.parse::<u32>().ok()?,
        hms.get(4..)?.parse::<f64>().ok()?,
    );
    let year = match f(3).parse::<i32>().ok()? {
        y if f(3).len() == 2 => {
            if y < 80 {
                2000 + y
            } else {
                1900 + y
            }
        }
        y => y,
    };
    let date = chrono::NaiveDate::from_ymd_opt(year, f(2).parse().ok()?, f(1).parse().ok()?)?;
    let time = chrono::NaiveTime::from_hms_opt(h, m, 0)?;
    if !(0.0..61.0).contains(&sec) {
        return None;
    }
    Some(NmeaData::Time {
        unix_s: date.and_time(time).and_utc().timestamp() as f64 + sec,
    })
}

/// What an encapsulated (`!`) or proprietary (`$P…`) sentence holds: AIS, or only a name (a
/// maker's own sentence — Garmin's PGRME, SiRF's PSRF… — is not read, and not wrong); `None`
/// for a talker's `$` sentence.
fn not_talker_data(s: &str, head: &str, kind: &str) -> Option<NmeaData> {
    if s.starts_with('$') && head.starts_with('P') {
        return Some(NmeaData::Other { kind: head.to_string() });
    }
    s.starts_with('!').then(|| match kind {
        "VDM" | "VDO" => NmeaData::Ais {
            line: s.to_string(),
            own: kind == "VDO",
        },
        _ => NmeaData::Other { kind: kind.to_string() },
    })
}

/// GLL with numeric (not fixed-width) ddmm.mmmm / dddmm.mmmm fields.
fn gll_tolerant(fields: &[&str], s: &str) -> Result<NmeaData, NmeaError> {
    let f = |i: usize| fields.get(i).copied().unwrap_or("");
    let angle = |v: &str, hemi: &str, neg: &str, name: &str, max: f64| -> Result<Option<f64>, NmeaError> {
        let Some(x) = opt_f64(v, name, s)? else { return Ok(None) };
        let deg = (x / 100.0).trunc();
        let min = x - deg * 100.0;
        if !(0.0..60.0).contains(&min) || deg > max {
            return Err(malformed(s, format!("{name} '{v}' is not degrees and minutes")));
        }
        let a = deg + min / 60.0;
        Ok(Some(if hemi == neg { -a } else { a }))
    };
    let lat = angle(f(0), f(1), "S", "latitude", 90.0)?;
    let lon = angle(f(2), f(3), "W", "longitude", 180.0)?;
    let valid = f(5) == "A" && f(6) != "N";
    let hms = f(4);
    let time_of_day_s = if hms.len() >= 6 && hms.is_char_boundary(6) {
        match (hms[0..2].parse::<f64>(), hms[2..4].parse::<f64>(), hms[4..].parse::<f64>()) {
            (Ok(h), Ok(m), Ok(x)) => Some(h * 3600.0 + m * 60.0 + x),
            _ => None,
        }
    } else {
        None
    };
    Ok(NmeaData::Fix(GnssFix {
        talker: s.get(1..3).unwrap_or("").to_string(),
        sentence: "GLL",
        position: if valid { latlon(lat, lon) } else { None },
        quality: if valid {
            if f(6) == "D" { FixQuality::Differential } else { FixQuality::Gps }
        } else {
            FixQuality::Invalid
        },
        satellites: None,
        hdop: None,
        sog_kn: None,
        cog_deg: None,
        time_of_day_s,
        date_days: None,
    }))
}

fn quality_of(f: nmea::sentences::FixType) -> FixQuality {
    use nmea::sentences::FixType as F;
    match f {
        F::Invalid => FixQuality::Invalid,
        F::Gps | F::Pps => FixQuality::Gps,
        F::DGps => FixQuality::Differential,
        F::Rtk | F::FloatRtk => FixQuality::Rtk,
        F::Estimated => FixQuality::Estimated,
        F::Manual => FixQuality::Manual,
        F::Simulation => FixQuality::Simulation,
    }
}

fn quality_of_mode(m: nmea::sentences::FaaMode) -> FixQuality {
    use nmea::sentences::FaaMode as M;
    match m {
        M::Autonomous | M::Caution | M::Precise | M::Unsafe => FixQuality::Gps,
        M::Differential => FixQuality::Differential,
        M::Estimated => FixQuality::Estimated,
        M::FloatRtk | M::FixedRtk => FixQuality::Rtk,
        M::Manual => FixQuality::Manual,
        M::DataNotValid => FixQuality::Invalid,
        M::Simulator => FixQuality::Simulation,
    }
}

fn tod(t: Option<chrono::NaiveTime>) -> Option<f64> {
    use chrono::Timelike;
    t.map(|t| t.num_seconds_from_midnight() as f64 + t.nanosecond() as f64 * 1e-9)
}

fn latlon(lat: Option<f64>, lon: Option<f64>) -> Option<LatLon> {
    match (lat, lon) {
        (Some(a), Some(o)) => Some(LatLon::new(a, o)).filter(|p| p.is_valid()),
        _ => None,
    }
}

/// The sentence types the nmea crate reads for Lookout (HDG, GSV, THS and GLL's fallback are
/// read here).
const READ_BY_CRATE: [&str; 8] = ["GGA", "RMC", "GLL", "GNS", "VTG", "HDT", "VHW", "ZDA"];

fn parse_with_crate(s: &str, kind: &str) -> Result<NmeaData, NmeaError> {
    use nmea::ParseResult as P;
    // Only what Lookout reads is parsed. A type the crate does not know was a parse error there
    // ("MapRes"), and one it knows but Lookout does not read was refused for what Lookout never
    // uses (the GoFree log's empty AAM, its VLW with its fields written over and over): such a
    // sentence is only not read.
    if !READ_BY_CRATE.contains(&kind) {
        return Ok(NmeaData::Other { kind: kind.to_string() });
    }
    let talker = s.get(1..3).unwrap_or("").to_string();
    let parsed = match nmea::parse_str(s) {
        Ok(p) => p,
        Err(nmea::Error::Unknown(_)) | Err(nmea::Error::Unsupported(_)) | Err(nmea::Error::DisabledSentence) => {
            return Ok(NmeaData::Other { kind: kind.to_string() });
        }
        Err(e) => return Err(malformed(s, e.to_string())),
    };
    Ok(match parsed {
        P::GGA(g) => NmeaData::Fix(GnssFix {
            position: latlon(g.latitude, g.longitude),
            quality: g.fix_type.map(quality_of).unwrap_or(FixQuality::Invalid),
            satellites: g.fix_satellites,
            hdop: g.hdop,
            time_of_day_s: tod(g.fix_time),
            ..no_fix(talker, "GGA")
        }),
        P::RMC(r) => NmeaData::Fix(rmc_fix(&r, talker)),
        P::GLL(g) => NmeaData::Fix(GnssFix {
            position: if g.valid { latlon(g.latitude, g.longitude) } else { None },
            quality: match (g.valid, g.faa_mode) {
                (false, _) => FixQuality::Invalid,
                (true, Some(m)) => quality_of_mode(m),
                (true, None) => FixQuality::Gps,
            },
            time_of_day_s: tod(g.fix_time),
            ..no_fix(talker, "GLL")
        }),
        P::GNS(g) => NmeaData::Fix(GnssFix {
            position: latlon(g.lat, g.lon),
            quality: if g.lat.is_some() { FixQuality::Gps } else { FixQuality::Invalid },
            satellites: Some(g.nsattelites as u32),
            hdop: g.hdop,
            time_of_day_s: tod(g.fix_time),
            ..no_fix(talker, "GNS")
        }),
        other => non_fix_data(other),
    })
}

/// A fix sentence with nothing in it yet: what the sentence gives is filled in over it.
fn no_fix(talker: String, sentence: &'static str) -> GnssFix {
    GnssFix {
        talker,
        sentence,
        position: None,
        quality: FixQuality::Invalid,
        satellites: None,
        hdop: None,
        sog_kn: None,
        cog_deg: None,
        time_of_day_s: None,
        date_days: None,
    }
}

/// RMC's fix: its FAA mode, where it has one, says more than its status.
fn rmc_fix(r: &nmea::sentences::RmcData, talker: String) -> GnssFix {
    use nmea::sentences::rmc::RmcStatusOfFix as St;
    let quality = match (r.status_of_fix, r.faa_mode) {
        (St::Invalid, _) => FixQuality::Invalid,
        (_, Some(m)) => quality_of_mode(m),
        (St::Differential, None) => FixQuality::Differential,
        (St::Autonomous, None) => FixQuality::Gps,
    };
    GnssFix {
        position: latlon(r.lat, r.lon),
        quality,
        sog_kn: r.speed_over_ground.map(f64::from),
        cog_deg: r.true_course.map(f64::from),
        time_of_day_s: tod(r.fix_time),
        date_days: r
            .fix_date
            .map(|d| (d - chrono::NaiveDate::from_ymd_opt(1970, 1, 1).unwrap_or_default()).num_days()),
        ..no_fix(talker, "RMC")
    }
}

/// The sentences that are not position fixes: course and speed, heading, water speed, time,
/// and the rest by name. A heading, speed or time sentence with its value empty says nothing:
/// it is only named.
fn non_fix_data(parsed: nmea::ParseResult) -> NmeaData {
    use nmea::ParseResult as P;
    match parsed {
        P::VTG(v) => NmeaData::CourseSpeed {
            cog_deg: v.true_course.map(f64::from),
            sog_kn: v.speed_over_ground.map(f64::from),
        },
        P::HDT(h) => match h.heading {
            Some(hd) => NmeaData::Heading {
                true_deg: hd as f64,
                sentence: "HDT",
            },
            None => NmeaData::Other { kind: "HDT".into() },
        },
        P::VHW(v) => match v.relative_speed_knots {
            Some(kn) => NmeaData::WaterSpeed {
                speed_kn: kn,
                heading_deg: v.heading_true,
            },
            None => NmeaData::Other { kind: "VHW".into() },
        },
        P::ZDA(z) => match (z.utc_date(), z.utc_time) {
            (Some(d), Some(t)) => NmeaData::Time {
                unix_s: d.and_time(t).and_utc().timestamp_micros() as f64 * 1e-6,
            },
            _ => NmeaData::Other { kind: "ZDA".into() },
        },
        other => NmeaData::Other {
            kind: format!("{:?}", nmea::SentenceType::from(&other)),
        },
    }
}

#[cfg(test)]
mod tests;
