//! A static prior map's files as a recording carries them: the map_server YAML, with its
//! `image` renamed to the image's attachment name, and the image's bytes unchanged, so a
//! replay writes them back and loads the same prior after the original files are gone.

use std::path::{Path, PathBuf};

use super::error::MapError;

/// Attachment name of the prior's YAML.
pub const PRIOR_YAML_NAME: &str = "prior_map.yaml";
/// Attachment names the prior's image may have (the image formats [`super::PriorMap`] reads).
pub const PRIOR_IMAGE_NAMES: [&str; 2] = ["prior_map.pgm", "prior_map.png"];
/// Largest prior file carried (a 20 000 px square PGM is 400 MB; this is well above real floor
/// plans and well below what a recording reader should hold in memory).
pub const MAX_PRIOR_FILE_BYTES: usize = 256 << 20;

/// The YAML and image of a map_server prior, named as their attachments.
#[derive(Debug, Clone, PartialEq)]
pub struct PriorMapFiles {
    /// The YAML, naming `image_name` as its image.
    pub yaml: Vec<u8>,
    /// One of [`PRIOR_IMAGE_NAMES`].
    pub image_name: String,
    pub image: Vec<u8>,
}

impl PriorMapFiles {
    /// Reads a map_server YAML and the image it names (relative to the YAML's folder or
    /// absolute); the YAML is re-written to name the image by its attachment name, every
    /// other field kept.
    pub fn read(yaml_path: impl AsRef<Path>) -> Result<Self, MapError> {
        let yaml_path = yaml_path.as_ref();
        let text = std::fs::read_to_string(yaml_path).map_err(|e| MapError::file(yaml_path, e))?;
        let mut meta: serde_yaml::Mapping =
            serde_yaml::from_str(&text).map_err(|e| MapError::file(yaml_path, e))?;
        let image_key = serde_yaml::Value::from("image");
        let Some(image) = meta.get(&image_key).and_then(|v| v.as_str()) else {
            return Err(MapError::file(yaml_path, "no `image` naming the map's image"));
        };
        let image_path = super::prior::image_path(yaml_path, image);
        let extension = image_path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let Some(image_name) =
            PRIOR_IMAGE_NAMES.iter().find(|n| n.ends_with(&format!(".{extension}")))
        else {
            return Err(MapError::file(&image_path, "not a .pgm or .png image"));
        };
        let image = std::fs::read(&image_path).map_err(|e| MapError::file(&image_path, e))?;
        meta.insert(image_key, serde_yaml::Value::from(*image_name));
        let yaml = serde_yaml::to_string(&meta).map_err(|e| MapError::file(yaml_path, e))?;
        let files = Self { yaml: yaml.into_bytes(), image_name: (*image_name).to_owned(), image };
        files.check()?;
        Ok(files)
    }

    /// The prior from a recording's attachments `(name, bytes)`: `None` when it carries
    /// none; an error names a YAML without an image, an image without a YAML, two images
    /// or an oversized file.
    pub fn from_attachments(attachments: &[(String, Vec<u8>)]) -> Result<Option<Self>, MapError> {
        let yaml = attachments.iter().find(|(n, _)| n == PRIOR_YAML_NAME);
        let mut images =
            attachments.iter().filter(|(n, _)| PRIOR_IMAGE_NAMES.contains(&n.as_str()));
        let image = images.next();
        let problem = match (yaml, image) {
            (None, None) => return Ok(None),
            (Some(_), None) => "a prior map YAML without its image",
            (None, Some(_)) => "a prior map image without its YAML",
            (Some(_), Some(_)) if images.next().is_some() => "two prior map images",
            (Some((_, yaml)), Some((name, image))) => {
                let files =
                    Self { yaml: yaml.clone(), image_name: name.clone(), image: image.clone() };
                files.check()?;
                return Ok(Some(files));
            }
        };
        Err(MapError::input("recording.prior_map", problem))
    }

    /// Writes the YAML and the image into `dir` (created when missing); returns the YAML's
    /// path, for `[map.obstacle] prior_map_yaml`.
    pub fn write_to(&self, dir: impl AsRef<Path>) -> Result<PathBuf, MapError> {
        let dir = dir.as_ref();
        self.check()?;
        std::fs::create_dir_all(dir).map_err(|e| MapError::file(dir, e))?;
        let image_path = dir.join(&self.image_name);
        std::fs::write(&image_path, &self.image).map_err(|e| MapError::file(&image_path, e))?;
        let yaml_path = dir.join(PRIOR_YAML_NAME);
        std::fs::write(&yaml_path, &self.yaml).map_err(|e| MapError::file(&yaml_path, e))?;
        Ok(yaml_path)
    }

    /// The image has one of the known names (never a path) and neither file is oversized.
    fn check(&self) -> Result<(), MapError> {
        if !PRIOR_IMAGE_NAMES.contains(&self.image_name.as_str()) {
            return Err(MapError::input(
                "recording.prior_map",
                format!("image name {:?} is not one of {PRIOR_IMAGE_NAMES:?}", self.image_name),
            ));
        }
        for (what, len) in [("YAML", self.yaml.len()), ("image", self.image.len())] {
            if len > MAX_PRIOR_FILE_BYTES {
                return Err(MapError::input(
                    "recording.prior_map",
                    format!("{what} of {len} bytes, limit {MAX_PRIOR_FILE_BYTES}"),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::PriorMap;
    use crate::map::obstacle::{PRIOR_FREE, PRIOR_OCCUPIED, PRIOR_UNKNOWN};

    fn prior() -> PriorMap {
        let (width, height) = (13, 7);
        let states = [PRIOR_FREE, PRIOR_OCCUPIED, PRIOR_UNKNOWN];
        let cells = (0..width * height).map(|i| states[(i * 7 + i / 5) % 3]).collect();
        PriorMap { width, height, resolution: 0.05, origin: [-1.0, 2.5, 0.0], cells }
    }

    #[test]
    fn a_prior_comes_back_from_its_files_after_the_originals_are_gone() {
        let original = tempfile::tempdir().unwrap();
        let prior = prior();
        let yaml = prior.write_map_server(original.path().join("floor")).unwrap();
        let files = PriorMapFiles::read(&yaml).unwrap();
        assert_eq!(files.image_name, "prior_map.pgm");
        drop(original);
        let attachments = vec![
            ("config.json".to_owned(), b"{}".to_vec()),
            (PRIOR_YAML_NAME.to_owned(), files.yaml.clone()),
            (files.image_name.clone(), files.image.clone()),
        ];
        let carried = PriorMapFiles::from_attachments(&attachments).unwrap().unwrap();
        assert_eq!(carried, files);
        let replay = tempfile::tempdir().unwrap();
        let path = carried.write_to(replay.path().join("prior")).unwrap();
        assert_eq!(PriorMap::load(&path).unwrap(), prior);
    }

    #[test]
    fn incomplete_or_odd_attachments_are_named() {
        let yaml = (PRIOR_YAML_NAME.to_owned(), b"image: prior_map.pgm".to_vec());
        let pgm = ("prior_map.pgm".to_owned(), b"P5".to_vec());
        let png = ("prior_map.png".to_owned(), b"png".to_vec());
        assert_eq!(PriorMapFiles::from_attachments(&[]).unwrap(), None);
        for (attachments, want) in [
            (vec![yaml.clone()], "without its image"),
            (vec![pgm.clone()], "without its YAML"),
            (vec![yaml.clone(), pgm.clone(), png], "two prior map images"),
        ] {
            let err = PriorMapFiles::from_attachments(&attachments).unwrap_err().to_string();
            assert!(err.contains(want), "{err}");
        }
        let odd = PriorMapFiles { yaml: yaml.1, image_name: "../x.pgm".into(), image: pgm.1 };
        let err = odd.write_to(std::env::temp_dir()).unwrap_err().to_string();
        assert!(err.contains("is not one of"), "{err}");
    }
}
