//! [`Image`]: an 8-bit RGB picture, written as PNG, and [`contact_sheet`],
//! which tiles the frames of a run into one picture.

use super::error::RenderError;
use super::png;

/// An 8-bit RGB image, rows top-down.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width·height·3` bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    /// Writes the image as a PNG file.
    pub fn write_png(&self, path: &std::path::Path) -> Result<(), RenderError> {
        png::write_rgb(path, self.width, self.height, &self.rgb).map_err(|source| RenderError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// The pixel at column `x`, row `y` (from the top).
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }
}

/// Tiles equally sized frames into a grid of `columns` (row by row); `None` when
/// there are no frames, `columns` is 0, or the sizes differ.
pub fn contact_sheet(frames: &[Image], columns: usize) -> Option<Image> {
    let first = frames.first()?;
    if columns == 0
        || frames
            .iter()
            .any(|f| f.width != first.width || f.height != first.height)
    {
        return None;
    }
    let rows = frames.len().div_ceil(columns);
    let (w, h) = (first.width as usize, first.height as usize);
    let sheet_w = w * columns;
    let mut rgb = vec![255u8; sheet_w * h * rows * 3];
    for (k, f) in frames.iter().enumerate() {
        let (cx, cy) = (k % columns, k / columns);
        for y in 0..h {
            let src = &f.rgb[y * w * 3..(y + 1) * w * 3];
            let dst = ((cy * h + y) * sheet_w + cx * w) * 3;
            rgb[dst..dst + w * 3].copy_from_slice(src);
        }
    }
    Some(Image {
        width: sheet_w as u32,
        height: (h * rows) as u32,
        rgb,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_sheet_places_frames_row_by_row() {
        let frame = |v: u8| Image {
            width: 2,
            height: 1,
            rgb: vec![v; 6],
        };
        let s = contact_sheet(&[frame(1), frame(2), frame(3)], 2).expect("sheet");
        assert_eq!((s.width, s.height), (4, 2));
        assert_eq!(s.pixel(0, 0), Some([1, 1, 1]));
        assert_eq!(s.pixel(2, 0), Some([2, 2, 2]));
        assert_eq!(s.pixel(1, 1), Some([3, 3, 3]));
        assert_eq!(
            s.pixel(3, 1),
            Some([255, 255, 255]),
            "an empty cell stays white"
        );
        assert!(contact_sheet(&[], 2).is_none());
        assert!(contact_sheet(
            &[
                frame(1),
                Image {
                    width: 1,
                    height: 1,
                    rgb: vec![0; 3]
                }
            ],
            2
        )
        .is_none());
    }
}
