//! A CT stack of binary slices (a multi-page TIFF or a folder of slice images): the voxel body the
//! clustering grows its spheres in when the particle was scanned rather than photographed.

use std::path::Path;

use super::ParticleError;
use crate::image::{FrameSequence, GrayImage};

/// The voxels of the stack at `path` (non-zero pixels inside), x fastest then y then the slice,
/// and its dimensions [width, height, slices]. Every slice must have the first one's size.
pub fn read_stack(path: &Path) -> Result<(Vec<bool>, [usize; 3]), ParticleError> {
    let name = path.display().to_string();
    // Image errors already begin with the file's name.
    let file_err = |message: String| ParticleError::File {
        path: name.clone(),
        message: message
            .strip_prefix(&format!("{name}: "))
            .map_or(message.clone(), str::to_string),
    };
    let mut seq =
        FrameSequence::open(&[path.to_path_buf()]).map_err(|e| file_err(e.to_string()))?;
    // A slice is inside or outside; how many bits its grey levels carry does not matter.
    seq.keep_sample_depth();
    let mut img = GrayImage::new(0, 0, 8);
    let mut inside = Vec::new();
    let mut size: Option<(u32, u32)> = None;
    let mut slices = 0usize;
    while seq
        .next_into(&mut img)
        .map_err(|e| file_err(e.to_string()))?
        .is_some()
    {
        match size {
            None => size = Some((img.width, img.height)),
            Some(s) if s != (img.width, img.height) => {
                return Err(file_err(format!(
                    "slice {slices} is {}x{}, the first was {}x{}",
                    img.width, img.height, s.0, s.1
                )));
            }
            _ => {}
        }
        let voxels = (inside.len() + img.pixels.len()) as u64;
        crate::limits::check(
            "voxels of the stack",
            voxels,
            crate::limits::MAX_STACK_VOXELS,
        )
        .map_err(|e| file_err(format!("slice {slices}: {e}")))?;
        inside.extend(img.pixels.iter().map(|&p| p > 0));
        slices += 1;
    }
    let (w, h) = size.ok_or_else(|| file_err("the stack holds no slices".into()))?;
    Ok((inside, [w as usize, h as usize, slices]))
}
