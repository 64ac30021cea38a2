//! MuJoCo simulation for tfswalk.
