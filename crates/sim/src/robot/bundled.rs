//! The robots that ship with tfswalk, embedded in the binary (T1 and K1 by reference to the league
//! package).

/// A robot that ships with tfswalk: name, description text, model text.
pub struct Bundled {
    /// Name used by `--robot`.
    pub name: &'static str,
    /// The description (TOML).
    pub toml: &'static str,
    /// The MJCF, or None when the description's `model` names a league robot (`rcsssmj:T1`),
    /// which is loaded from the installed `rcsssmj` package instead of being copied.
    pub mjcf: Option<&'static str>,
}

/// The bundled robots, embedded in the binary (T1 and K1 by reference to the league package).
pub const BUNDLED: &[Bundled] = &[
    Bundled {
        name: "robonova",
        toml: include_str!("../../../../robots/robonova/robonova.toml"),
        mjcf: Some(include_str!("../../../../robots/robonova/robonova.xml")),
    },
    Bundled {
        name: "nao",
        toml: include_str!("../../../../robots/nao/nao.toml"),
        mjcf: Some(include_str!("../../../../robots/nao/nao.xml")),
    },
    Bundled {
        name: "t1",
        toml: include_str!("../../../../robots/t1/t1.toml"),
        mjcf: None,
    },
    Bundled {
        name: "k1",
        toml: include_str!("../../../../robots/k1/k1.toml"),
        mjcf: None,
    },
];
