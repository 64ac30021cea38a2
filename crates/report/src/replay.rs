//! Replays: one self-contained HTML file that plays walks in 3D in any browser, offline.
//!
//! The page embeds three things: the replay document (JSON, [`ReplayDoc`], in a
//! `<script id="tfswalk-replay" type="application/json">` element), three.js with its
//! OrbitControls (`assets/three.bundle.js`, built from pinned npm versions by
//! `scripts/build-replay-js.sh` and committed, so nobody needs npm) and the player
//! (`assets/replay.js`). Opening it needs no network, no server and no GL beyond the browser's.
//!
//! The document, format `tfswalk-replay` version 1:
//! * `bodies` — the names of the bodies that carry visible geoms; `torso` indexes the torso among
//!   them (the camera follows it, the overlay measures it).
//! * `geoms` — each visible geom: `body`, `type` (sphere, capsule, cylinder, ellipsoid, box, mesh),
//!   `size` (MuJoCo's: radius / half-length / half-sizes, m), `pos` and `quat` (w, x, y, z) in the
//!   body's frame, `rgba`, and `mesh` (index into `meshes`) for meshes.
//! * `meshes` — `vertices` (float32 x y z) and `faces` (uint32 triangles), base64, little-endian.
//! * `lanes` — one walk each: `label`, `offset` (m, where the lane is drawn, added to its poses),
//!   `times` (float32 s since the robot was placed) and `poses` (float32, seven numbers a body a
//!   frame: world position m and quaternion w x y z, bodies in `bodies` order), `walk_start` (s),
//!   `start` (the torso's x, y when walking started, m) and the trial's `outcome`.
//!
//! [`read`] gets the document back from a page, so tools and tests can check what a replay holds.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The format name in every replay document.
pub const FORMAT: &str = "tfswalk-replay";
/// The document version this crate writes and reads.
pub const VERSION: u32 = 1;

const TEMPLATE: &str = include_str!("../assets/replay.html");
const THREE: &str = include_str!("../assets/three.bundle.js");
const PLAYER: &str = include_str!("../assets/replay.js");

/// A replay: the robot's visible geometry once, and one lane per walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayDoc {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The robot's name.
    pub robot: String,
    /// Frames per second the poses were sampled at (the last frame of a lane may come sooner).
    pub fps: f64,
    /// The robot's size (m, its standing height): the camera's distance scales with it.
    pub extent: f64,
    /// Index of the torso in `bodies`.
    pub torso: usize,
    /// The bodies that carry visible geoms.
    pub bodies: Vec<String>,
    /// The visible geoms.
    pub geoms: Vec<ReplayGeom>,
    /// The meshes the geoms use.
    pub meshes: Vec<ReplayMesh>,
    /// The walks.
    pub lanes: Vec<Lane>,
}

/// One visible geom on its body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayGeom {
    /// Index into [`ReplayDoc::bodies`].
    pub body: usize,
    /// sphere, capsule, cylinder, ellipsoid, box or mesh.
    #[serde(rename = "type")]
    pub kind: String,
    /// MuJoCo's size parameters (m).
    pub size: [f64; 3],
    /// Position in the body's frame (m).
    pub pos: [f64; 3],
    /// Orientation in the body's frame (w, x, y, z).
    pub quat: [f64; 4],
    /// Colour.
    pub rgba: [f32; 4],
    /// Index into [`ReplayDoc::meshes`] for a mesh.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<usize>,
}

/// A triangle mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayMesh {
    /// Vertex positions, x y z per vertex.
    pub vertices: Packed<f32>,
    /// Triangles, three vertex indices each.
    pub faces: Packed<u32>,
}

/// One walk's trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lane {
    /// What the player shows for it (the gait's name).
    pub label: String,
    /// Where the lane is drawn: added to its poses (m, x and y).
    pub offset: [f64; 2],
    /// Frame times since the robot was placed (s).
    pub times: Packed<f32>,
    /// Seven numbers a body a frame: position (m) and quaternion (w, x, y, z).
    pub poses: Packed<f32>,
    /// When walking started (s).
    pub walk_start: f64,
    /// The torso's x, y when walking started (m).
    pub start: [f64; 2],
    /// The trial's outcome.
    pub outcome: Outcome,
}

impl Lane {
    /// Body `body`'s pose at frame `frame`: position and quaternion (w, x, y, z).
    pub fn pose(&self, bodies: usize, frame: usize, body: usize) -> [f32; 7] {
        let k = (frame * bodies + body) * 7;
        self.poses.0[k..k + 7].try_into().expect("seven numbers")
    }
}

/// A trial's outcome, as eq. 9 scores it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Forward distance (m).
    pub x: f64,
    /// Lateral deviation (m).
    pub y: f64,
    /// Seconds walked without falling.
    pub time: f64,
    /// It fell while walking.
    pub fell: bool,
    /// The posture was not held while settling.
    pub unstable: bool,
    /// Eq. 9.
    pub fitness: f64,
}

/// Numbers stored as base64 of their little-endian bytes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Packed<T>(pub Vec<T>);

/// A number that [`Packed`] stores as four little-endian bytes.
pub trait Word: Copy {
    /// Its bytes.
    fn bytes(self) -> [u8; 4];
    /// From its bytes.
    fn of(b: [u8; 4]) -> Self;
}

impl Word for f32 {
    fn bytes(self) -> [u8; 4] {
        self.to_le_bytes()
    }
    fn of(b: [u8; 4]) -> Self {
        f32::from_le_bytes(b)
    }
}

impl Word for u32 {
    fn bytes(self) -> [u8; 4] {
        self.to_le_bytes()
    }
    fn of(b: [u8; 4]) -> Self {
        u32::from_le_bytes(b)
    }
}

impl<T: Word> Serialize for Packed<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let bytes: Vec<u8> = self.0.iter().flat_map(|v| v.bytes()).collect();
        s.serialize_str(&STANDARD.encode(bytes))
    }
}

impl<'de, T: Word> Deserialize<'de> for Packed<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        let bytes = STANDARD.decode(text).map_err(serde::de::Error::custom)?;
        if bytes.len() % 4 != 0 {
            return Err(serde::de::Error::custom(
                "packed numbers: length not a multiple of 4",
            ));
        }
        Ok(Packed(
            bytes
                .chunks_exact(4)
                .map(|c| T::of(c.try_into().expect("four bytes")))
                .collect(),
        ))
    }
}

/// Why a page is not a replay this crate can read.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// No replay document in the page.
    #[error("no tfswalk replay document in the page")]
    Missing,
    /// The document does not parse.
    #[error("the replay document does not parse: {0}")]
    Json(#[from] serde_json::Error),
    /// Another format or version.
    #[error(
        "a replay document of format '{0}' version {1} (this tfswalk reads {FORMAT} {VERSION})"
    )]
    Version(String, u32),
    /// Frames and bodies disagree.
    #[error("lane '{0}': {1}")]
    Inconsistent(String, String),
}

impl ReplayDoc {
    /// Checks that every lane's poses hold seven numbers a body for each of its frames and every
    /// index points at something.
    pub fn check(&self) -> Result<(), ReplayError> {
        let nb = self.bodies.len();
        if self.torso >= nb {
            return Err(ReplayError::Inconsistent(
                "-".into(),
                format!("torso index {} with {nb} bodies", self.torso),
            ));
        }
        for lane in &self.lanes {
            let bad = |msg: String| Err(ReplayError::Inconsistent(lane.label.clone(), msg));
            let frames = lane.times.0.len();
            if frames == 0 {
                return bad("no frames".into());
            }
            if lane.poses.0.len() != frames * nb * 7 {
                return bad(format!(
                    "{} pose numbers for {frames} frames of {nb} bodies",
                    lane.poses.0.len()
                ));
            }
        }
        Ok(())
    }

    /// The page that plays this replay.
    pub fn html(&self) -> String {
        // serde_json escapes quotes and control characters; "</" would still end the script
        // element, and "<!--" would open a comment, so both are escaped as JSON allows.
        let json = serde_json::to_string(self)
            .expect("a replay serializes")
            .replace("</", "<\\/")
            .replace("<!--", "<\\u0021--");
        let title = format!(
            "tfswalk replay: {} on {}",
            self.lanes
                .iter()
                .map(|l| l.label.as_str())
                .collect::<Vec<_>>()
                .join(" vs "),
            self.robot
        );
        let title = title
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        fill(
            TEMPLATE,
            &[
                ("{{TITLE}}", &title),
                ("{{DOCUMENT}}", &json),
                ("{{THREE}}", THREE),
                ("{{PLAYER}}", PLAYER),
            ],
        )
    }
}

/// The template with each marker replaced once, in one pass (a value's text is never searched).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    for (marker, value) in values {
        let at = rest.find(marker).expect("the template has every marker");
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + marker.len()..];
    }
    out.push_str(rest);
    out
}

/// The replay document embedded in a page written by [`ReplayDoc::html`], checked.
pub fn read(html: &str) -> Result<ReplayDoc, ReplayError> {
    const OPEN: &str = "<script id=\"tfswalk-replay\" type=\"application/json\">";
    let start = html.find(OPEN).ok_or(ReplayError::Missing)? + OPEN.len();
    let end = html[start..]
        .find("</script>")
        .ok_or(ReplayError::Missing)?;
    let doc: ReplayDoc = serde_json::from_str(&html[start..start + end])?;
    if doc.format != FORMAT || doc.version != VERSION {
        return Err(ReplayError::Version(doc.format, doc.version));
    }
    doc.check()?;
    Ok(doc)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> ReplayDoc {
        ReplayDoc {
            format: FORMAT.into(),
            version: VERSION,
            robot: "r</script><b>".into(),
            fps: 30.0,
            extent: 0.3,
            torso: 0,
            bodies: vec!["torso".into()],
            geoms: vec![ReplayGeom {
                body: 0,
                kind: "box".into(),
                size: [0.1, 0.1, 0.1],
                pos: [0.0; 3],
                quat: [1.0, 0.0, 0.0, 0.0],
                rgba: [1.0, 0.0, 0.0, 1.0],
                mesh: None,
            }],
            meshes: vec![],
            lanes: vec![Lane {
                label: "a <!-- b".into(),
                offset: [0.0, 0.0],
                times: Packed(vec![0.0, 0.5]),
                poses: Packed(vec![
                    0.0, 0.0, 0.3, 1.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.3, 1.0, 0.0, 0.0, 0.0,
                ]),
                walk_start: 0.25,
                start: [0.0, 0.0],
                outcome: Outcome {
                    x: 0.1,
                    y: 0.0,
                    time: 0.25,
                    fell: false,
                    unstable: false,
                    fitness: 0.1,
                },
            }],
        }
    }

    #[test]
    fn a_page_gives_its_document_back_even_with_markup_in_names() {
        let d = doc();
        let html = d.html();
        assert_eq!(read(&html).unwrap(), d);
        assert_eq!(html.matches("</script>").count(), 3);
        assert!(
            html.contains(
                "<title>tfswalk replay: a &lt;!-- b on r&lt;/script&gt;&lt;b&gt;</title>"
            )
        );
    }

    #[test]
    fn inconsistent_frames_are_refused() {
        let mut d = doc();
        d.lanes[0].poses.0.pop();
        let err = read(&d.html()).unwrap_err().to_string();
        assert!(
            err.contains("13 pose numbers for 2 frames of 1 bodies"),
            "{err}"
        );
        assert!(matches!(read("<html></html>"), Err(ReplayError::Missing)));
    }
}
