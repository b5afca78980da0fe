//! A 64-bit content hash (not cryptographic: it detects accidents, such as an
//! edited scene or a truncated file, not forgery) and the hash of a scene with
//! its assets.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use crate::math::rng::splitmix64;

/// Incremental hash of bytes: 8-byte words mixed through SplitMix64.
#[derive(Clone, Debug)]
pub struct Hasher {
    state: u64,
    len: u64,
    tail: Vec<u8>,
}

impl Default for Hasher {
    fn default() -> Self {
        Hasher {
            state: 0x243F_6A88_85A3_08D3,
            len: 0,
            tail: Vec::with_capacity(8),
        }
    }
}

impl Hasher {
    /// Adds `bytes`; the result depends on the concatenation only, not on how it is cut.
    pub fn update(&mut self, mut bytes: &[u8]) {
        self.len += bytes.len() as u64;
        if !self.tail.is_empty() {
            let take = (8 - self.tail.len()).min(bytes.len());
            self.tail.extend_from_slice(&bytes[..take]);
            bytes = &bytes[take..];
            if self.tail.len() == 8 {
                let w = u64::from_le_bytes(self.tail[..].try_into().unwrap_or([0; 8]));
                self.mix(w);
                self.tail.clear();
            }
        }
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.mix(u64::from_le_bytes([
                c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7],
            ]));
        }
        self.tail.extend_from_slice(chunks.remainder());
    }

    fn mix(&mut self, w: u64) {
        self.state = splitmix64(self.state ^ w).rotate_left(17);
    }

    /// The hash of everything added.
    pub fn finish(&self) -> u64 {
        let mut last = [0u8; 8];
        last[..self.tail.len()].copy_from_slice(&self.tail);
        splitmix64(splitmix64(self.state ^ u64::from_le_bytes(last)) ^ self.len)
    }
}

/// Hash of `bytes`.
pub fn hash_bytes(bytes: &[u8]) -> u64 {
    let mut h = Hasher::default();
    h.update(bytes);
    h.finish()
}

/// The files a scene file names: every word of its text (split at markup,
/// quotes and white space) that resolves, relative to the scene's folder, to an
/// existing file other than the scene itself. This catches meshes (`plyFile`,
/// `_data` files), textures and environment maps whatever element names them.
pub fn scene_assets(scene: &Path, text: &str) -> Vec<PathBuf> {
    let dir = scene.parent().unwrap_or(Path::new("."));
    let mut found = BTreeSet::new();
    for word in text.split(|c: char| c.is_whitespace() || "<>\"'=".contains(c)) {
        if word.is_empty() || !word.contains('.') || word.len() > 4096 {
            continue;
        }
        let candidate = dir.join(word);
        if candidate.is_file() && candidate != scene {
            found.insert(candidate);
        }
    }
    found.into_iter().collect()
}

/// Hash of a scene file and every asset it names ([`scene_assets`]), with each
/// asset's name, so that editing, replacing or renaming any of them changes it.
pub fn scene_hash(scene: &Path) -> std::io::Result<u64> {
    let bytes = std::fs::read(scene)?;
    let mut h = Hasher::default();
    h.update(&bytes);
    let text = String::from_utf8_lossy(&bytes);
    for asset in scene_assets(scene, &text) {
        h.update(asset.to_string_lossy().as_bytes());
        h.update(&std::fs::read(&asset)?);
    }
    Ok(h.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_is_independent_of_how_bytes_are_fed() {
        let data: Vec<u8> = (0..1000u32).map(|i| (i * 7 % 251) as u8).collect();
        let whole = hash_bytes(&data);
        let mut h = Hasher::default();
        for c in data.chunks(13) {
            h.update(c);
        }
        assert_eq!(h.finish(), whole);
        let mut changed = data.clone();
        changed[500] ^= 1;
        assert_ne!(hash_bytes(&changed), whole);
        assert_ne!(hash_bytes(&data[..999]), whole);
    }

    #[test]
    fn scene_hash_covers_named_assets() {
        let dir = std::env::temp_dir().join(format!("ember-hash-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let scene = dir.join("s.xml");
        std::fs::write(
            &scene,
            "<Scene><Mesh><PlyFile>m.ply</PlyFile></Mesh></Scene>",
        )
        .unwrap();
        std::fs::write(dir.join("m.ply"), "one").unwrap();
        let a = scene_hash(&scene).unwrap();
        assert_eq!(
            scene_assets(&scene, &std::fs::read_to_string(&scene).unwrap()).len(),
            1
        );
        std::fs::write(dir.join("m.ply"), "two").unwrap();
        let b = scene_hash(&scene).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_ne!(a, b);
    }
}
