//! Bit-packed binary radar images (seed 000 Ph2-A/B: "binary raster, transparent where there
//! is no echo").
//!
//! Row-major, north up, row 0 at the top (north), 64 pixels to a word, so that the Jaccard
//! index of eq. 3 is a few AND/OR/popcount instructions per 64 pixels.

use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum ImageError {
    #[error("{file}: cannot read the image: {reason}")]
    Read { file: String, reason: String },
    #[error("{what}: the image is empty ({width}×{height})")]
    Empty { what: String, width: usize, height: usize },
    #[error("{what}: {width}×{height} is larger than the 8192×8192 this accepts")]
    TooLarge { what: String, width: usize, height: usize },
    #[error("{what}: {len} bytes of image data, expected {expected} for {width}×{height}")]
    BadData {
        what: String,
        len: usize,
        expected: usize,
        width: usize,
        height: usize,
    },
}

/// A binary image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BinaryImage {
    pub width: usize,
    pub height: usize,
    words_per_row: usize,
    bits: Vec<u64>,
}

pub const MAX_SIDE: usize = 8192;

impl BinaryImage {
    pub fn new(width: usize, height: usize) -> Self {
        let words_per_row = width.div_ceil(64);
        BinaryImage {
            width,
            height,
            words_per_row,
            bits: vec![0; words_per_row * height],
        }
    }

    pub fn words_per_row(&self) -> usize {
        self.words_per_row
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> bool {
        x < self.width && y < self.height && self.bits[y * self.words_per_row + x / 64] >> (x % 64) & 1 == 1
    }

    #[inline]
    pub fn set(&mut self, x: usize, y: usize, on: bool) {
        if x < self.width && y < self.height {
            let w = &mut self.bits[y * self.words_per_row + x / 64];
            if on {
                *w |= 1 << (x % 64);
            } else {
                *w &= !(1 << (x % 64));
            }
        }
    }

    pub fn row(&self, y: usize) -> &[u64] {
        &self.bits[y * self.words_per_row..(y + 1) * self.words_per_row]
    }

    /// Pixels set in both (same size; a persistence filter over two sweeps: land stays, sea
    /// clutter and noise, which change from sweep to sweep, mostly go).
    pub fn and(&self, other: &BinaryImage) -> BinaryImage {
        assert_eq!((self.width, self.height), (other.width, other.height), "images of different sizes");
        BinaryImage {
            bits: self.bits.iter().zip(&other.bits).map(|(a, b)| a & b).collect(),
            ..self.clone()
        }
    }

    pub fn count_ones(&self) -> u64 {
        self.bits.iter().map(|w| w.count_ones() as u64).sum()
    }

    /// 64 pixels of row `y` starting at column `x` (may be negative or past the edge: outside
    /// is empty).
    #[inline]
    pub fn word_at(&self, x: isize, y: usize) -> u64 {
        if y >= self.height {
            return 0;
        }
        let row = self.row(y);
        let (wi, shift) = (x.div_euclid(64), x.rem_euclid(64) as u32);
        let get = |i: isize| if i >= 0 && (i as usize) < row.len() { row[i as usize] } else { 0 };
        let lo = get(wi);
        let mut w = if shift == 0 { lo } else { (lo >> shift) | (get(wi + 1) << (64 - shift)) };
        // mask off columns past the image's width
        let end = self.width as isize - x;
        if end < 64 {
            w &= if end <= 0 { 0 } else { (1u64 << end) - 1 };
        }
        w
    }

    /// The window of `w`×`h` pixels whose top-left is (`x`, `y`) (outside: empty).
    pub fn crop(&self, x: isize, y: isize, w: usize, h: usize) -> BinaryImage {
        let mut out = BinaryImage::new(w, h);
        for r in 0..h {
            let sy = y + r as isize;
            if sy < 0 || sy as usize >= self.height {
                continue;
            }
            for k in 0..out.words_per_row {
                let mut word = self.word_at(x + 64 * k as isize, sy as usize);
                let end = w as isize - 64 * k as isize;
                if end < 64 {
                    word &= (1u64 << end) - 1;
                }
                out.bits[r * out.words_per_row + k] = word;
            }
        }
        out
    }

    /// Halves the resolution: a pixel is set where any of its four is (echoes do not vanish).
    pub fn downsample2(&self) -> BinaryImage {
        // the even bits of a word, packed into its low half
        fn pack_even(mut x: u64) -> u64 {
            x &= 0x5555_5555_5555_5555;
            x = (x | (x >> 1)) & 0x3333_3333_3333_3333;
            x = (x | (x >> 2)) & 0x0f0f_0f0f_0f0f_0f0f;
            x = (x | (x >> 4)) & 0x00ff_00ff_00ff_00ff;
            x = (x | (x >> 8)) & 0x0000_ffff_0000_ffff;
            (x | (x >> 16)) & 0x0000_0000_ffff_ffff
        }
        let mut out = BinaryImage::new(self.width.div_ceil(2), self.height.div_ceil(2));
        for y in 0..out.height {
            let r0 = self.row(2 * y);
            let r1 = if 2 * y + 1 < self.height { self.row(2 * y + 1) } else { r0 };
            for (k, o) in out.bits[y * out.words_per_row..(y + 1) * out.words_per_row].iter_mut().enumerate() {
                let word = |i: usize| r0.get(i).map_or(0, |a| a | r1[i]);
                let (lo, hi) = (word(2 * k), word(2 * k + 1));
                *o = pack_even(lo | (lo >> 1)) | (pack_even(hi | (hi >> 1)) << 32);
            }
        }
        out
    }

    /// Rotated by `deg` clockwise about the centre (nearest neighbour), same size.
    pub fn rotated(&self, deg: f64) -> BinaryImage {
        if deg == 0.0 {
            return self.clone();
        }
        let mut out = BinaryImage::new(self.width, self.height);
        let (s, c) = deg.to_radians().sin_cos();
        let (cx, cy) = (self.width as f64 / 2.0, self.height as f64 / 2.0);
        let (w, h) = (self.width as f64, self.height as f64);
        let ones = self.count_ones() as usize;
        if ones * 20 < self.width * self.height {
            // sparse (radar pictures are): only output pixels next to where a set pixel lands
            // can come from one, so test those with the same inverse mapping as below
            let source = |x: usize, y: usize| {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                (c * dx + s * dy + cx, -s * dx + c * dy + cy)
            };
            for (wi, &word) in self.bits.iter().enumerate() {
                let mut bits = word;
                while bits != 0 {
                    let b = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let (x, y) = ((wi % self.words_per_row) * 64 + b, wi / self.words_per_row);
                    // forward: where this pixel's centre lands
                    let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                    let (fx, fy) = (c * dx - s * dy + cx, s * dx + c * dy + cy);
                    for oy in (fy as isize - 1)..=(fy as isize + 1) {
                        for ox in (fx as isize - 1)..=(fx as isize + 1) {
                            if ox < 0 || oy < 0 || ox as usize >= self.width || oy as usize >= self.height {
                                continue;
                            }
                            let (sx, sy) = source(ox as usize, oy as usize);
                            if sx >= 0.0 && sy >= 0.0 && sx < w && sy < h && sx as usize == x && sy as usize == y {
                                out.set(ox as usize, oy as usize, true);
                            }
                        }
                    }
                }
            }
            return out;
        }
        for y in 0..self.height {
            // output pixel (x, y) comes from the source turned back (image y grows south);
            // along a row the source moves by (c, −s) per pixel
            let dy = y as f64 + 0.5 - cy;
            let mut sx = c * (0.5 - cx) + s * dy + cx;
            let mut sy = -s * (0.5 - cx) + c * dy + cy;
            let row = y * out.words_per_row;
            for x in 0..self.width {
                if sx >= 0.0 && sy >= 0.0 && sx < w && sy < h {
                    let (ix, iy) = (sx as usize, sy as usize);
                    if self.bits[iy * self.words_per_row + ix / 64] >> (ix % 64) & 1 == 1 {
                        out.bits[row + x / 64] |= 1 << (x % 64);
                    }
                }
                sx += c;
                sy -= s;
            }
        }
        out
    }

    /// The packed words as little-endian bytes (for the voyage database).
    pub fn to_bytes(&self) -> Vec<u8> {
        self.bits.iter().flat_map(|w| w.to_le_bytes()).collect()
    }

    /// The inverse of [`to_bytes`](Self::to_bytes); `what` names the data in an error.
    pub fn from_bytes(width: usize, height: usize, bytes: &[u8], what: &str) -> Result<Self, ImageError> {
        if width == 0 || height == 0 {
            return Err(ImageError::Empty {
                what: what.into(),
                width,
                height,
            });
        }
        if width > MAX_SIDE || height > MAX_SIDE {
            return Err(ImageError::TooLarge {
                what: what.into(),
                width,
                height,
            });
        }
        let mut im = BinaryImage::new(width, height);
        let expected = im.bits.len() * 8;
        if bytes.len() != expected {
            return Err(ImageError::BadData {
                what: what.into(),
                len: bytes.len(),
                expected,
                width,
                height,
            });
        }
        for (w, b) in im.bits.iter_mut().zip(bytes.chunks_exact(8)) {
            *w = u64::from_le_bytes(b.try_into().expect("8 bytes"));
        }
        // bits past the width are never set
        if width % 64 != 0 {
            let mask = (1u64 << (width % 64)) - 1;
            for y in 0..height {
                let i = y * im.words_per_row + im.words_per_row - 1;
                im.bits[i] &= mask;
            }
        }
        Ok(im)
    }

    /// Reads a PNG (or any format the `image` crate was built with): a pixel is an echo where
    /// it is opaque (alpha ≥ 128) and bright (its largest colour channel ≥ 128) — the blue and
    /// yellow images of the paper, a white-on-black or a grey radar picture alike.
    pub fn read(path: &std::path::Path) -> Result<Self, ImageError> {
        let file = path.display().to_string();
        let img = image::open(path).map_err(|e| ImageError::Read {
            file: file.clone(),
            reason: e.to_string(),
        })?;
        let rgba = img.to_rgba8();
        let (w, h) = (rgba.width() as usize, rgba.height() as usize);
        if w == 0 || h == 0 {
            return Err(ImageError::Empty {
                what: file,
                width: w,
                height: h,
            });
        }
        if w > MAX_SIDE || h > MAX_SIDE {
            return Err(ImageError::TooLarge {
                what: file,
                width: w,
                height: h,
            });
        }
        let mut out = BinaryImage::new(w, h);
        for (x, y, p) in rgba.enumerate_pixels() {
            let [r, g, b, a] = p.0;
            if a >= 128 && r.max(g).max(b) >= 128 {
                out.set(x as usize, y as usize, true);
            }
        }
        Ok(out)
    }

    /// Writes the image as a PNG in `rgba` where set, transparent elsewhere.
    pub fn write_png(&self, path: &std::path::Path, rgba: [u8; 4]) -> Result<(), image::ImageError> {
        let mut img = image::RgbaImage::new(self.width as u32, self.height as u32);
        for y in 0..self.height {
            for x in 0..self.width {
                if self.get(x, y) {
                    img.put_pixel(x as u32, y as u32, image::Rgba(rgba));
                }
            }
        }
        img.save(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_round_trip_and_bad_data_is_named() {
        let mut im = BinaryImage::new(100, 3);
        im.set(99, 2, true);
        im.set(0, 0, true);
        let b = im.to_bytes();
        assert_eq!(BinaryImage::from_bytes(100, 3, &b, "frame 7").unwrap(), im);
        let e = BinaryImage::from_bytes(100, 3, &b[..10], "frame 7").unwrap_err();
        assert!(e.to_string().contains("frame 7") && e.to_string().contains("expected 48"), "{e}");
        assert!(BinaryImage::from_bytes(0, 3, &[], "frame 8").is_err());
    }

    #[test]
    fn word_at_shifts_and_masks() {
        let mut im = BinaryImage::new(100, 2);
        for x in [0, 5, 63, 64, 70, 99] {
            im.set(x, 1, true);
        }
        for off in [-70isize, -5, 0, 1, 5, 63, 64, 65, 99, 120] {
            let w = im.word_at(off, 1);
            for b in 0..64 {
                let x = off + b;
                let want = x >= 0 && im.get(x as usize, 1);
                assert_eq!(w >> b & 1 == 1, want, "offset {off} bit {b}");
            }
        }
        assert_eq!(im.word_at(0, 5), 0);
    }

    #[test]
    fn crop_downsample_rotate() {
        let mut im = BinaryImage::new(130, 90);
        for x in 10..120 {
            im.set(x, 45, true);
        }
        let c = im.crop(-5, 40, 70, 10);
        assert_eq!(c.count_ones(), 70 - 15);
        assert!(c.get(15, 5) && !c.get(14, 5));
        let d = im.downsample2();
        assert_eq!((d.width, d.height), (65, 45));
        assert_eq!(d.count_ones(), 55);
        // a horizontal band turned 90° is vertical
        for x in 10..120 {
            im.set(x, 44, true);
            im.set(x, 46, true);
        }
        let r = im.rotated(90.0);
        assert!(r.get(65, 20) && r.get(65, 70) && !r.get(20, 45));
        // the sparse path gives exactly the dense one
        let mut dense = BinaryImage::new(130, 90);
        for y in 0..90 {
            for x in 0..130 {
                dense.set(x, y, (x * 7 + y * 3) % 5 != 0);
            }
        }
        for deg in [-3.0, 1.5, 2.0, 37.0] {
            let sparse_src = im.clone();
            let want = {
                // dense reference: the same image padded with many ones elsewhere, rotated, then
                // compared on im's pixels only is not possible; compare against a brute rotation
                let mut o = BinaryImage::new(130, 90);
                let (s, c) = (deg as f64).to_radians().sin_cos();
                for y in 0..90 {
                    for x in 0..130 {
                        let (dx, dy) = (x as f64 + 0.5 - 65.0, y as f64 + 0.5 - 45.0);
                        let (sx, sy) = (c * dx + s * dy + 65.0, -s * dx + c * dy + 45.0);
                        if sx >= 0.0 && sy >= 0.0 && sparse_src.get(sx as usize, sy as usize) {
                            o.set(x, y, true);
                        }
                    }
                }
                o
            };
            assert_eq!(sparse_src.rotated(deg), want, "{deg}°");
            assert!(dense.rotated(deg).count_ones() > 0);
        }
    }
}
