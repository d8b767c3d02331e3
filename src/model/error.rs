//! Errors of the elbow model: reading and validating a model file, meshing it, and building and
//! solving its FE model (spiders without nodes, a joint model a strategy cannot take, and the
//! FE engine's own errors, wrapped with their source).
//!
//! Every variant names the field or the item at fault so that a person editing a model file can
//! find it without reading code. Nothing here knows about HTTP status codes; the service maps
//! these to problem+json itself. Depends on: serde_json's and `fem`'s error types only.

use thiserror::Error;

/// What can go wrong when reading, validating or meshing a model.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The text is not valid JSON or does not have the model file's shape (unknown or missing
    /// field, wrong type). serde_json's message carries line and column.
    #[error("model file is malformed: {0}")]
    Parse(#[from] serde_json::Error),

    /// The model file could not be read from disk.
    #[error("cannot read model file {path}: {source}")]
    Io {
        /// The path that was asked for.
        path: String,
        /// The operating system's reason.
        source: std::io::Error,
    },

    /// `format_version` is not one this code understands.
    #[error("unsupported model format_version {found} (this build reads {supported})")]
    UnsupportedVersion {
        /// The version in the file.
        found: u32,
        /// The version this build reads.
        supported: u32,
    },

    /// A muscle id is not one of the seven known ids (docs/CONVENTIONS.md, Muscles).
    #[error("unknown muscle id {id:?}; known ids: {known}")]
    UnknownMuscle {
        /// The id found in the file.
        id: String,
        /// The known ids, comma separated.
        known: String,
    },

    /// The same muscle is listed twice.
    #[error("muscle {id:?} is listed more than once")]
    DuplicateMuscle {
        /// The repeated id.
        id: String,
    },

    /// A body id is unknown, repeated or missing.
    #[error("body error: {detail}")]
    Body {
        /// What is wrong with which body.
        detail: String,
    },

    /// A muscle path point is in a frame that its position in the path does not allow
    /// (paths run scapula → humerus → forearm, with exactly one forearm point, the insertion).
    #[error("muscle {muscle:?} point {index}: frame {found} is not allowed here ({expected})")]
    PointFrame {
        /// The muscle.
        muscle: String,
        /// Index of the point in the path (0 = origin).
        index: usize,
        /// The frame found.
        found: String,
        /// What the rule expects.
        expected: String,
    },

    /// An attachment (origin or insertion) declared on a body does not lie on that body's
    /// surface: either the point is wrong or it belongs to another body.
    #[error(
        "muscle {muscle:?} {end} is {distance_mm:.2} mm from the surface of body {body:?} \
         (allowed {tolerance_mm} mm): is it on the wrong body?"
    )]
    AttachmentOffBody {
        /// The muscle.
        muscle: String,
        /// "origin" or "insertion".
        end: &'static str,
        /// The body the file says the point is on.
        body: String,
        /// Signed distance from the body surface (positive outside).
        distance_mm: f64,
        /// The allowed distance (`attachment_tolerance_mm`).
        tolerance_mm: f64,
    },

    /// The mesh size is outside the range the mesher supports.
    #[error("mesh size h = {h_mm} mm is out of range [{min_mm}, {max_mm}] mm")]
    MeshSizeOutOfRange {
        /// The requested size.
        h_mm: f64,
        /// Smallest allowed.
        min_mm: f64,
        /// Largest allowed.
        max_mm: f64,
    },

    /// A direction vector is zero or not of unit length (within 1e-3).
    #[error("{field} must be a unit vector (|v| = {norm:.6})")]
    BadAxis {
        /// The field.
        field: String,
        /// Its Euclidean norm.
        norm: f64,
    },

    /// A quantity that must be strictly positive is not (mass, radius, area, modulus, …).
    #[error("{field} must be > 0 (found {value})")]
    NotPositive {
        /// The field.
        field: String,
        /// The value found.
        value: f64,
    },

    /// A number is NaN or infinite, or outside its physical range (e.g. Poisson's ratio).
    #[error("{field} is out of range: {detail}")]
    OutOfRange {
        /// The field.
        field: String,
        /// Why.
        detail: String,
    },

    /// Meshing produced no element for a body (h too coarse for its shape, or empty shape).
    #[error("body {body:?} has no element at h = {h_mm} mm")]
    EmptyMesh {
        /// The body.
        body: String,
        /// The mesh size used.
        h_mm: f64,
    },

    /// The bodies of a segment that must be joined (ulna and radius) came out disconnected.
    #[error("segment {segment:?} is not one connected mesh at h = {h_mm} mm ({components} parts)")]
    Disconnected {
        /// The segment.
        segment: String,
        /// The mesh size used.
        h_mm: f64,
        /// Number of connected parts found.
        components: usize,
    },

    /// The FE engine refused or failed a solve of the elbow (a mechanism, a bad spider, …).
    #[error("FE solve of the elbow failed: {0}")]
    Fem(#[from] crate::fem::FemError),

    /// A spider (RBE2) found no free surface nodes to hold on to.
    #[error("spider {spider:?} at {point:?} found no free surface nodes to attach to")]
    EmptySpider {
        /// Spider name.
        spider: String,
        /// Its independent point, segment frame, mm.
        point: [f64; 3],
    },

    /// The requested computation needs another joint model.
    #[error("{0}")]
    JointModel(String),

    /// No slack set of a pose's tension-only rods meets the exit conditions (every active rod
    /// in tension, every slack one compressed): the pose has no tension-only equilibrium.
    #[error("tension-only solve of the elbow failed: {0}")]
    TensionOnly(String),
}
