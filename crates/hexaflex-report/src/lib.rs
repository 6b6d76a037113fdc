//! The hexaflex study report and its figures, shared by the `hexaflex` command and the Python
//! package.
//!
//! * [`report`]: the whole study as one self-contained HTML page with its figures beside it
//!   (`hexaflex report`, `hexaflex.Model.report`).
//! * [`plot`]: every figure (geometry, modes, responses, Bode diagrams, histograms, sweeps,
//!   workspace maps, the interactive 3D view) as SVG, PNG or PDF, drawn with `plotters` and
//!   rendered with `resvg`/`svg2pdf` around one embedded font.
//! * [`bode`]: the frequency-response comparison behind `hexaflex bode` and the Bode figures.
//! * [`output`]: the rules every written file follows (atomic, regular files only, finite,
//!   terminal-safe), and [`interrupt`]: the temporaries removed on SIGINT and SIGTERM.
//!
//! The physics is the library's (`hexaflex`); this crate only arranges, draws and writes it.

pub mod bode;
pub mod interrupt;
pub mod output;
pub mod plot;
pub mod report;
