//! Elements whose table is picked by a `kind` key (`[[forces]]`): each kind is a struct of its
//! own, and [`kind_enum!`] declares the enum of kinds from one line per kind.
//!
//! Reading is `kind` first, then that kind's struct (which denies unknown keys), so an element
//! is read whole before its kind is known. The keys of a kind, for messages, are the ones the
//! struct's serde derive declares ([`fields_of`]).

use serde::de::{self, DeserializeOwned, DeserializeSeed, EnumAccess, VariantAccess, Visitor};
use serde::{Deserializer, Serialize};
use std::fmt;

/// Declares an enum of kinds, each variant holding its kind's table (a struct that derives
/// `Serialize` and `Deserialize` with `deny_unknown_fields`):
///
/// ```text
/// kind_enum! {
///     /// The kinds of force element.
///     pub enum ForceKind {
///         /// `kind = "body_damping"`: ...
///         "body_damping" => BodyDamping(BodyDampingDef),
///     }
/// }
/// ```
///
/// The enum gets `KINDS` (the names in files), `kind()`, `keys(kind)` (the keys of a kind's
/// table), `read(kind, table)` and `write(name, serializer)` (the element as one table). A
/// kind's struct lists its keys as fields: `#[serde(flatten)]` would hide them from
/// [`fields_of`], and messages would list none.
macro_rules! kind_enum {
    (
        $(#[$meta:meta])*
        pub enum $kinds:ident {
            $( $(#[$vmeta:meta])* $kind:literal => $variant:ident($table:ty), )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq)]
        pub enum $kinds {
            $( $(#[$vmeta])* $variant($table), )+
        }

        impl $kinds {
            /// The kinds as written in files (`kind = "..."`), in declaration order.
            pub const KINDS: &'static [&'static str] = &[$($kind),+];

            /// The kind as written in files.
            pub fn kind(&self) -> &'static str {
                match self {
                    $( Self::$variant(_) => $kind, )+
                }
            }

            /// The keys of a kind's table besides `name` and `kind`, in declaration order;
            /// `None` for an unknown kind.
            pub(crate) fn keys(kind: &str) -> Option<&'static [&'static str]> {
                match kind {
                    $( $kind => Some($crate::schema::kinds::fields_of::<$table>()), )+
                    _ => None,
                }
            }

            // reads the table of `kind` (without `name` and `kind`)
            pub(crate) fn read<'de, D: serde::Deserializer<'de>>(
                kind: &str,
                table: D,
            ) -> Result<Self, D::Error> {
                match kind {
                    $( $kind => <$table as serde::Deserialize>::deserialize(table).map(Self::$variant), )+
                    _ => Err(serde::de::Error::unknown_variant(kind, Self::KINDS)),
                }
            }

            // writes the element as one table: `name`, `kind` and the kind's keys
            pub(crate) fn write<S: serde::Serializer>(
                &self,
                name: &str,
                s: S,
            ) -> Result<S::Ok, S::Error> {
                match self {
                    $( Self::$variant(table) => serde::Serialize::serialize(
                        &$crate::schema::kinds::Row { name, kind: $kind, table },
                        s,
                    ), )+
                }
            }
        }
    };
}
pub(crate) use kind_enum;

/// An element as written: `name`, `kind` and the keys of its kind's table.
#[derive(Serialize)]
pub(crate) struct Row<'a, T: Serialize> {
    /// The element's name.
    pub(crate) name: &'a str,
    /// Its kind as written in files.
    pub(crate) kind: &'static str,
    /// The kind's table.
    #[serde(flatten)]
    pub(crate) table: &'a T,
}

/// Reads `kind = "..."` as one of the given kinds; another name is serde's "unknown variant"
/// error, as for any enum.
pub(crate) struct Tag(pub(crate) &'static [&'static str]);

impl<'de> DeserializeSeed<'de> for Tag {
    type Value = &'static str;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<&'static str, D::Error> {
        d.deserialize_enum("kind", self.0, self)
    }
}

impl<'de> Visitor<'de> for Tag {
    type Value = &'static str;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("the name of a kind")
    }

    fn visit_enum<A: EnumAccess<'de>>(self, data: A) -> Result<&'static str, A::Error> {
        // the name is checked inside the variant's seed, where the parser knows its position
        let (kind, variant) = data.variant_seed(Name(self.0))?;
        variant.unit_variant()?;
        Ok(kind)
    }
}

// the name of a kind, one of the list
struct Name(&'static [&'static str]);

impl<'de> DeserializeSeed<'de> for Name {
    type Value = &'static str;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<&'static str, D::Error> {
        d.deserialize_identifier(self)
    }
}

impl<'de> Visitor<'de> for Name {
    type Value = &'static str;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("the name of a kind")
    }

    fn visit_str<E: de::Error>(self, name: &str) -> Result<&'static str, E> {
        self.0
            .iter()
            .copied()
            .find(|k| *k == name)
            .ok_or_else(|| E::unknown_variant(name, self.0))
    }
}

/// The keys of a struct's table as its serde derive declares them, in declaration order: the
/// derive tells a deserializer its field names in `deserialize_struct`, and this one keeps
/// them (empty for a type that is not a struct).
pub(crate) fn fields_of<T: DeserializeOwned>() -> &'static [&'static str] {
    match T::deserialize(FieldNames) {
        Err(FieldList(fields)) => fields,
        Ok(_) => &[],
    }
}

// a deserializer that only learns the field names of the struct asked of it
struct FieldNames;

// the "error" that carries the field names out
#[derive(Debug)]
struct FieldList(&'static [&'static str]);

impl fmt::Display for FieldList {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "fields {:?}", self.0)
    }
}

impl std::error::Error for FieldList {}

impl de::Error for FieldList {
    fn custom<T: fmt::Display>(_: T) -> Self {
        FieldList(&[])
    }
}

impl<'de> Deserializer<'de> for FieldNames {
    type Error = FieldList;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, FieldList> {
        Err(FieldList(&[]))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, FieldList> {
        Err(FieldList(fields))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Deserialize)]
    #[allow(dead_code)]
    struct Two {
        first: f64,
        #[serde(default)]
        second: Option<String>,
    }

    #[test]
    fn the_fields_of_a_struct_come_in_declaration_order() {
        assert_eq!(fields_of::<Two>(), ["first", "second"]);
        assert!(fields_of::<f64>().is_empty());
    }

    #[test]
    fn a_tag_names_the_kinds_it_knows() {
        let kinds = &["spring", "damper"];
        let ok: toml::Value = "spring".into();
        assert_eq!(Tag(kinds).deserialize(ok).unwrap(), "spring");
        let e = Tag(kinds)
            .deserialize(toml::Value::from("sprung"))
            .unwrap_err();
        assert_eq!(
            e.message(),
            "unknown variant `sprung`, expected `spring` or `damper`"
        );
    }
}
