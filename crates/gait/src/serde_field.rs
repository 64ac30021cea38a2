//! Defaults and skip predicates for the optional numeric fields of the project's files (gait,
//! omni, robot, course and tracking files): `#[serde(default = "gait::serde_field::one")]` and
//! `#[serde(skip_serializing_if = "gait::serde_field::is_zero")]` keep a field that holds its
//! default out of the JSON written, so that older files and newer ones read alike.

/// The default 1.0 of a field that scales or shares (`#[serde(default = ...)]`).
pub fn one() -> f64 {
    1.0
}

/// Whether a field holds 0.0, its default (`#[serde(skip_serializing_if = ...)]`).
pub fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// Whether a field holds 1.0, its default (`#[serde(skip_serializing_if = ...)]`).
pub fn is_one(v: &f64) -> bool {
    *v == 1.0
}
