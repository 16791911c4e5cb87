//! The chart colours, in one place: the report's SVG charts and the recording's 2D plots
//! draw their series in the same order of the same colours, so a structure has one colour
//! in both.

/// Series colours: colours that stay apart for the colour-blind (Okabe-Ito), then
/// darker shades of the same hues, so a chart with up to 14 series never repeats a colour.
pub const CHART_PALETTE: [[u8; 3]; 14] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
    [120, 120, 120],
    [240, 228, 66],
    [0, 60, 100],
    [130, 55, 0],
    [0, 95, 70],
    [130, 60, 100],
    [150, 100, 0],
    [30, 30, 30],
];
