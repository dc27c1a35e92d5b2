//! Writing rendered frames to files: PNG stills, directories of PNG
//! frames and looping GIFs, always atomically ([`files`]: a temporary file
//! or directory beside the target, renamed when complete; [`gif`]: the
//! GIF encoder; [`movie`]: the frame loop of every raster export).

pub mod files;
pub mod gif;
pub mod movie;

pub use files::{AtomicDir, AtomicFile, ExportError, check_replaceable_dir, write_file, write_png};
pub use gif::{GifPalette, GifWriter, gif_delay_cs};
