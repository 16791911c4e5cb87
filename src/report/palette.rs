//! The chart colours, in one place. The report's SVG charts and the recording's 2D plots
//! have used different palettes from the start; both stay as they are so every output
//! keeps its colours.

/// The report's SVG charts: colours that stay apart for the colour-blind (Okabe-Ito), then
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

/// The recording's 2D plots (landscape, pole-zero, nonlinearities, correlation): the
/// first six `tab10` colours.
pub const RECORDING_PALETTE: [[u8; 3]; 6] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
];
