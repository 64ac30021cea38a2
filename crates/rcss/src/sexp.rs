//! S-expressions as the league server writes and reads them: atoms and lists, several top-level
//! expressions concatenated without an outer list, any field order.

use std::fmt;
use thiserror::Error;

/// A parsed S-expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Sexp {
    /// A bare word or number.
    Atom(String),
    /// A parenthesised list.
    List(Vec<Sexp>),
}

/// Why a payload is not a sequence of S-expressions.
#[derive(Debug, Error, PartialEq)]
#[error("malformed S-expression at byte {pos}: {msg}")]
pub struct SexpError {
    /// Byte offset of the problem.
    pub pos: usize,
    /// What is wrong.
    pub msg: &'static str,
}

impl Sexp {
    /// The atom's text.
    pub fn atom(&self) -> Option<&str> {
        match self {
            Sexp::Atom(a) => Some(a),
            Sexp::List(_) => None,
        }
    }

    /// The list's items (empty for an atom).
    pub fn items(&self) -> &[Sexp] {
        match self {
            Sexp::List(l) => l,
            Sexp::Atom(_) => &[],
        }
    }

    /// The first item's text: a list's name, `GS` in `(GS (t 0.0) …)`.
    pub fn head(&self) -> Option<&str> {
        self.items().first().and_then(Sexp::atom)
    }

    /// The first child list named `name` (`(t 0.0)` in `(GS (t 0.0))`), wherever it stands.
    pub fn child(&self, name: &str) -> Option<&Sexp> {
        self.items().iter().find(|c| c.head() == Some(name))
    }

    /// The numbers after a list's head: `(p 1 2 3)` → [1, 2, 3]; None if any is not a number.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        self.items()
            .iter()
            .skip(1)
            .map(|x| x.atom().and_then(|a| a.parse().ok()))
            .collect()
    }

    /// The text of the atom after a list's head: `(pm BeforeKickOff)` → `BeforeKickOff`.
    pub fn value(&self) -> Option<&str> {
        self.items().get(1).and_then(Sexp::atom)
    }

    /// A list of atoms: `Sexp::list(["beam", "1", "2"])`.
    pub fn list<I: IntoIterator<Item = S>, S: Into<String>>(items: I) -> Sexp {
        Sexp::List(items.into_iter().map(|s| Sexp::Atom(s.into())).collect())
    }
}

impl fmt::Display for Sexp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sexp::Atom(a) => f.write_str(a),
            Sexp::List(items) => {
                f.write_str("(")?;
                for (i, it) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(" ")?;
                    }
                    write!(f, "{it}")?;
                }
                f.write_str(")")
            }
        }
    }
}

/// Parses every top-level expression of a payload: `(a 1)(b (c 2))` → two lists. Whitespace
/// between and inside expressions is free; a bare top-level atom is kept as an atom.
pub fn parse_all(text: &str) -> Result<Vec<Sexp>, SexpError> {
    let bytes = text.as_bytes();
    let mut stack: Vec<Vec<Sexp>> = Vec::new();
    let mut top = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        match c {
            b'(' => {
                stack.push(Vec::new());
                i += 1;
            }
            b')' => {
                let list = stack.pop().ok_or(SexpError {
                    pos: i,
                    msg: "unbalanced ')'",
                })?;
                let e = Sexp::List(list);
                match stack.last_mut() {
                    Some(parent) => parent.push(e),
                    None => top.push(e),
                }
                i += 1;
            }
            c if c.is_ascii_whitespace() => i += 1,
            _ => {
                let start = i;
                while i < bytes.len()
                    && !bytes[i].is_ascii_whitespace()
                    && bytes[i] != b'('
                    && bytes[i] != b')'
                {
                    i += 1;
                }
                let atom = Sexp::Atom(text[start..i].to_string());
                match stack.last_mut() {
                    Some(parent) => parent.push(atom),
                    None => top.push(atom),
                }
            }
        }
    }
    if !stack.is_empty() {
        return Err(SexpError {
            pos: bytes.len(),
            msg: "unterminated list (missing ')')",
        });
    }
    Ok(top)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_concatenated_expressions_in_any_order_and_round_trips() {
        let text = "(time (now 290.51))(GS (t 0.0)(pm BeforeKickOff)) (pos (n torso_pos) (p -2.017 0.0 0.655))";
        let all = parse_all(text).unwrap();
        assert_eq!(all.len(), 3);
        assert_eq!(all[1].child("pm").unwrap().value(), Some("BeforeKickOff"));
        assert_eq!(
            all[2].child("p").unwrap().numbers().unwrap(),
            vec![-2.017, 0.0, 0.655]
        );
        let again = parse_all(&all[2].to_string()).unwrap();
        assert_eq!(again[0], all[2]);
        let swapped = parse_all("(GS (pm PlayOn) (t 1.5))").unwrap();
        assert_eq!(swapped[0].child("t").unwrap().numbers().unwrap(), vec![1.5]);
    }

    #[test]
    fn unbalanced_input_is_an_error_not_a_panic() {
        assert!(parse_all("(a (b 1)").is_err());
        assert!(parse_all("a))").is_err());
        assert_eq!(parse_all("").unwrap(), vec![]);
    }
}
