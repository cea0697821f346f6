//! The chart's colour tables: S-52's colour tokens for day, dusk and night, as sRGB.
//!
//! Day follows S-52's DAY table (the sRGB values OpenCPN and most ECDIS use for it, rounded);
//! dusk and night keep S-52's intent — a black deep-water background, dim land, the safety
//! contour and dangers still the most visible lines — with values chosen here, not copied from
//! the standard's CIE tables. Indexed by [`ChartColour`] in the order of [`ChartColour::ALL`].

use crate::core::enc::portrayal::ChartColour;
use egui::Color32;

pub type ChartTable = [Color32; ChartColour::ALL.len()];

const fn rgb(r: u8, g: u8, b: u8) -> Color32 {
    Color32::from_rgb(r, g, b)
}

/// In the order of `ChartColour::ALL`: NODTA DEPIT DEPVS DEPMS DEPMD DEPDW LANDA LANDF CSTLN
/// DEPCN DEPSC SNDG1 SNDG2 CHBLK CHGRD CHGRF CHWHT CHRED CHGRN CHYLW CHMGD CHMGF CHBRN LITRD
/// LITGN LITYW TRFCD.
pub const DAY: ChartTable = [
    rgb(163, 180, 183),
    rgb(131, 178, 149),
    rgb(115, 182, 239),
    rgb(152, 197, 242),
    rgb(186, 213, 225),
    rgb(212, 234, 238),
    rgb(201, 185, 122),
    rgb(139, 102, 31),
    rgb(82, 90, 92),
    rgb(125, 137, 140),
    rgb(82, 90, 92),
    rgb(125, 137, 140),
    rgb(7, 7, 7),
    rgb(7, 7, 7),
    rgb(125, 137, 140),
    rgb(163, 180, 183),
    rgb(212, 234, 238),
    rgb(241, 84, 105),
    rgb(104, 228, 86),
    rgb(244, 218, 72),
    rgb(197, 69, 195),
    rgb(211, 166, 233),
    rgb(177, 145, 57),
    rgb(241, 84, 105),
    rgb(104, 228, 86),
    rgb(244, 218, 72),
    rgb(197, 69, 195),
];

pub const DUSK: ChartTable = [
    rgb(50, 56, 58),
    rgb(36, 62, 46),
    rgb(22, 64, 104),
    rgb(16, 46, 78),
    rgb(10, 28, 42),
    rgb(0, 0, 0),
    rgb(62, 55, 30),
    rgb(52, 38, 12),
    rgb(150, 160, 162),
    rgb(90, 100, 104),
    rgb(200, 208, 210),
    rgb(120, 130, 134),
    rgb(215, 220, 222),
    rgb(170, 176, 178),
    rgb(110, 120, 124),
    rgb(80, 90, 94),
    rgb(170, 176, 178),
    rgb(200, 60, 75),
    rgb(70, 170, 60),
    rgb(190, 170, 50),
    rgb(170, 60, 170),
    rgb(90, 60, 110),
    rgb(120, 98, 40),
    rgb(200, 60, 75),
    rgb(70, 170, 60),
    rgb(190, 170, 50),
    rgb(170, 60, 170),
];

pub const NIGHT: ChartTable = [
    rgb(22, 24, 25),
    rgb(14, 24, 18),
    rgb(9, 26, 44),
    rgb(6, 18, 32),
    rgb(4, 11, 17),
    rgb(0, 0, 0),
    rgb(26, 23, 12),
    rgb(22, 16, 5),
    rgb(64, 68, 70),
    rgb(38, 42, 44),
    rgb(86, 90, 92),
    rgb(52, 56, 58),
    rgb(92, 96, 98),
    rgb(70, 74, 76),
    rgb(46, 50, 52),
    rgb(32, 36, 38),
    rgb(70, 74, 76),
    rgb(96, 26, 32),
    rgb(28, 74, 24),
    rgb(84, 74, 22),
    rgb(78, 26, 78),
    rgb(40, 26, 48),
    rgb(50, 40, 16),
    rgb(96, 26, 32),
    rgb(28, 74, 24),
    rgb(84, 74, 22),
    rgb(78, 26, 78),
];

/// The colour of `c` in `table`.
pub fn colour(table: &ChartTable, c: ChartColour) -> Color32 {
    table[c as usize]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_follow_the_order_of_the_tokens() {
        for (i, c) in ChartColour::ALL.iter().enumerate() {
            assert_eq!(*c as usize, i, "{c:?}");
        }
        // at night deep water is black and the safety contour outshines the other contours
        let lum = |c: Color32| c.r() as u32 + c.g() as u32 + c.b() as u32;
        for t in [&DUSK, &NIGHT] {
            assert_eq!(colour(t, ChartColour::DEPDW), Color32::BLACK);
            assert!(lum(colour(t, ChartColour::DEPSC)) > lum(colour(t, ChartColour::DEPCN)));
        }
        // by day the shallows are the darker blue
        assert!(lum(colour(&DAY, ChartColour::DEPVS)) < lum(colour(&DAY, ChartColour::DEPDW)));
    }
}
