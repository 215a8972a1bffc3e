//! [`Rgba`]: a captured frame as 8-bit RGBA rows, written and read as PNG, shrunk and
//! laid out in grids (the screenshot, the recording and the style grid share it).

use std::path::Path;

use bevy::prelude::*;

/// A frame: 8-bit RGBA rows, top first.
#[derive(Clone, Debug, PartialEq)]
pub struct Rgba {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl Rgba {
    /// A captured image's pixels, as RGBA.
    pub fn of_image(image: &Image) -> Result<Rgba, String> {
        let rgba = image
            .clone()
            .try_into_dynamic()
            .map_err(|e| e.to_string())?
            .to_rgba8();
        Ok(Rgba {
            width: rgba.width(),
            height: rgba.height(),
            data: rgba.into_raw(),
        })
    }

    /// Writes the frame as a PNG at `path`, atomically (`write_file_atomically`): a write
    /// that fails leaves what was at `path` as it was.
    pub fn save_png(&self, path: &Path) -> Result<(), String> {
        let named = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let bytes = self.png_bytes().map_err(|e| named(&e))?;
        bevy_grass_wind::presets::write_file_atomically(path, &bytes).map_err(|e| named(&e))
    }

    /// The image as the bytes of an 8-bit RGBA PNG.
    pub fn png_bytes(&self) -> Result<Vec<u8>, png::EncodingError> {
        let mut bytes = Vec::new();
        let mut png = png::Encoder::new(&mut bytes, self.width, self.height);
        png.set_color(png::ColorType::Rgba);
        png.set_depth(png::BitDepth::Eight);
        png.write_header()?.write_image_data(&self.data)?;
        Ok(bytes)
    }

    /// Reads a PNG (any 8-bit colour type, as RGBA).
    pub fn load_png(path: &Path) -> Result<Rgba, String> {
        let named = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = std::fs::File::open(path).map_err(|e| named(&e))?;
        let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = decoder.read_info().map_err(|e| named(&e))?;
        let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
        let info = reader.next_frame(&mut buf).map_err(|e| named(&e))?;
        // In usize: a u32 product of a large image's sides would wrap.
        let pixels = info.width as usize * info.height as usize;
        let channels = match info.color_type {
            png::ColorType::Rgba => 4,
            png::ColorType::Rgb => 3,
            other => return Err(named(&format!("a {other:?} PNG: RGB or RGBA expected"))),
        };
        if pixels.checked_mul(channels).is_none_or(|n| n > buf.len()) {
            return Err(named(&format!(
                "a {} × {} PNG whose pixels its frame does not hold",
                info.width, info.height
            )));
        }
        let data = match info.color_type {
            png::ColorType::Rgba => buf[..pixels * 4].to_vec(),
            png::ColorType::Rgb => buf[..pixels * 3]
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect(),
            other => return Err(named(&format!("a {other:?} PNG: RGB or RGBA expected"))),
        };
        Ok(Rgba {
            width: info.width,
            height: info.height,
            data,
        })
    }

    /// A grid of `tiles`, `columns` a row, each shrunk to at most `width` wide, in
    /// order, left to right and top to bottom (all shrunk to the first's size).
    pub fn grid(tiles: &[Rgba], columns: u32, width: u32) -> Option<Rgba> {
        let small: Vec<Rgba> = tiles.iter().map(|t| t.at_most(width)).collect();
        let (w, h) = (small.first()?.width, small.first()?.height);
        let columns = columns.max(1);
        let rows = (small.len() as u32).div_ceil(columns);
        let mut out = Rgba {
            width: w * columns,
            height: h * rows,
            data: vec![0; (w * columns * h * rows * 4) as usize],
        };
        for (k, tile) in small.iter().enumerate() {
            let (cx, cy) = (k as u32 % columns, k as u32 / columns);
            for y in 0..h.min(tile.height) {
                let from = (y * tile.width * 4) as usize;
                let to = (((cy * h + y) * out.width + cx * w) * 4) as usize;
                let n = (w.min(tile.width) * 4) as usize;
                out.data[to..to + n].copy_from_slice(&tile.data[from..from + n]);
            }
        }
        Some(out)
    }

    /// The frame shrunk by a whole factor (each pixel the mean of a `k × k` square) to
    /// at most `width` pixels wide.
    pub fn at_most(&self, width: u32) -> Rgba {
        let k = self.width.div_ceil(width.max(1)).max(1);
        if k == 1 {
            return self.clone();
        }
        let (w, h) = ((self.width / k).max(1), (self.height / k).max(1));
        let mut data = Vec::with_capacity((w * h * 4) as usize);
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0u32; 4];
                for dy in 0..k {
                    for dx in 0..k {
                        let (sx, sy) = (
                            (x * k + dx).min(self.width - 1),
                            (y * k + dy).min(self.height - 1),
                        );
                        let at = ((sy * self.width + sx) * 4) as usize;
                        for (c, s) in sum.iter_mut().enumerate() {
                            *s += u32::from(self.data[at + c]);
                        }
                    }
                }
                data.extend(sum.map(|s| (s / (k * k)) as u8));
            }
        }
        Rgba {
            width: w,
            height: h,
            data,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GIF_WIDTH: u32 = crate::record::GIF_WIDTH;

    #[test]
    fn frames_shrink_by_whole_factors_to_the_gifs_width() {
        let frame = Rgba {
            width: 1280,
            height: 720,
            data: (0..1280 * 720 * 4).map(|i| (i % 251) as u8).collect(),
        };
        let small = frame.at_most(GIF_WIDTH);
        assert_eq!((small.width, small.height), (640, 360));
        assert_eq!(small.data.len(), 640 * 360 * 4);
        // The first pixel is the mean of the first 2 × 2.
        let mean = |c: usize| {
            let at = |x: usize, y: usize| u32::from(frame.data[(y * 1280 + x) * 4 + c]);
            ((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1)) / 4) as u8
        };
        assert_eq!(&small.data[..4], &[mean(0), mean(1), mean(2), mean(3)]);
        assert_eq!(frame.at_most(2000), frame);
    }

    #[test]
    fn a_grid_lays_tiles_out_in_rows_in_order_and_reads_back() {
        let tile = |v: u8| Rgba {
            width: 4,
            height: 2,
            data: vec![v; 4 * 2 * 4],
        };
        let tiles: Vec<Rgba> = (1..=5).map(|k| tile(k * 40)).collect();
        let grid = Rgba::grid(&tiles, 3, 4).expect("a grid");
        assert_eq!((grid.width, grid.height), (12, 4));
        let at = |x: u32, y: u32| grid.data[((y * 12 + x) * 4) as usize];
        // Row one: tiles 1, 2, 3; row two: tiles 4, 5 and black.
        assert_eq!([at(0, 0), at(5, 1), at(11, 0)], [40, 80, 120]);
        assert_eq!([at(0, 2), at(7, 3), at(8, 3)], [160, 200, 0]);
        assert_eq!(Rgba::grid(&[], 3, 4), None);
        let path = std::env::temp_dir().join(format!("grass-grid-{}.png", std::process::id()));
        grid.save_png(&path).expect("written");
        assert_eq!(Rgba::load_png(&path).expect("read"), grid);
        let _ = std::fs::remove_file(&path);
    }
}
