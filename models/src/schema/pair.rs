//! Pairs `[u, w]` read with their length checked: serde's fixed-size arrays take the first
//! two items of a longer array and drop the rest without a word, so `gravity = [0, -9.81, 0]`
//! or an outline vertex with three coordinates would be read as something else than written.

use serde::de::{Deserialize, Deserializer, Error, SeqAccess, Visitor};
use std::fmt;

/// A pair `[u, w]` that is exactly two numbers.
struct Pair([f64; 2]);

struct PairVisitor;

impl<'de> Visitor<'de> for PairVisitor {
    type Value = Pair;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a pair [u, w]")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Pair, A::Error> {
        let mut items = Vec::with_capacity(2);
        while let Some(x) = seq.next_element::<f64>()? {
            items.push(x);
        }
        match items[..] {
            [u, w] => Ok(Pair([u, w])),
            _ => Err(A::Error::invalid_length(items.len(), &self)),
        }
    }
}

impl<'de> Deserialize<'de> for Pair {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(PairVisitor)
    }
}

/// A pair, for `#[serde(deserialize_with = "pair::one")]`.
pub(crate) fn one<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    Pair::deserialize(d).map(|p| p.0)
}

/// An optional pair.
pub(crate) fn optional<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
    Option::<Pair>::deserialize(d).map(|p| p.map(|p| p.0))
}

/// An optional list of pairs (an outline, the points of a table).
pub(crate) fn optional_list<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
    Option::<Vec<Pair>>::deserialize(d).map(|v| v.map(|v| v.into_iter().map(|p| p.0).collect()))
}

#[cfg(test)]
mod tests {
    #[derive(serde::Deserialize, Debug)]
    struct Doc {
        #[serde(deserialize_with = "super::one")]
        g: [f64; 2],
        #[serde(default, deserialize_with = "super::optional_list")]
        outline: Option<Vec<[f64; 2]>>,
    }

    #[test]
    fn a_pair_is_two_numbers_and_a_longer_or_shorter_array_is_refused() {
        let d: Doc = toml::from_str("g = [0.0, -9.81]\noutline = [[0, 0], [1, 0]]").unwrap();
        assert_eq!(d.g, [0.0, -9.81]);
        assert_eq!(d.outline, Some(vec![[0.0, 0.0], [1.0, 0.0]]));
        for (text, n) in [
            ("g = [0.0, -9.81, 0.0]", 3),
            ("g = [1.0]", 1),
            ("g = [0.0, 0.0]\noutline = [[0, 0], [1, 0, 2]]", 3),
        ] {
            let e = toml::from_str::<Doc>(text).unwrap_err().to_string();
            assert!(
                e.contains(&format!("invalid length {n}, expected a pair [u, w]")),
                "{text}: {e}"
            );
        }
    }
}
