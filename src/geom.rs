//! Plane geometry: the horizontal position type [`Vec2`] and its serde forms.
//!
//! Every position in uavsim is horizontal (x, y) in the paper's normalised length unit; the
//! altitude H is a mission constant (docs/model.md, section 1). Files store a point as
//! `[x, y]` and a route as `[[x, y], ...]`.

/// A horizontal position or displacement (x, y) in the normalised length unit.
pub type Vec2 = nalgebra::Vector2<f64>;

/// Serialize a [`Vec2`] as `[x, y]`.
pub(crate) mod vec2_serde {
    use super::Vec2;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &Vec2, s: S) -> Result<S::Ok, S::Error> {
        [v.x, v.y].serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec2, D::Error> {
        let [x, y] = <[f64; 2]>::deserialize(d)?;
        Ok(Vec2::new(x, y))
    }
}

/// Serialize an `Option<Vec2>` as `[x, y]` (with `skip_serializing_if` for `None`).
pub(crate) mod vec2_option_serde {
    use super::Vec2;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &Option<Vec2>, s: S) -> Result<S::Ok, S::Error> {
        v.map(|v| [v.x, v.y]).serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec2>, D::Error> {
        Ok(<Option<[f64; 2]>>::deserialize(d)?.map(|[x, y]| Vec2::new(x, y)))
    }
}

/// Serialize a `Vec<Vec2>` as `[[x, y], ...]`.
pub(crate) mod vec2_list_serde {
    use super::Vec2;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &[Vec2], s: S) -> Result<S::Ok, S::Error> {
        v.iter()
            .map(|p| [p.x, p.y])
            .collect::<Vec<_>>()
            .serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec2>, D::Error> {
        let v = Vec::<[f64; 2]>::deserialize(d)?;
        Ok(v.into_iter().map(|[x, y]| Vec2::new(x, y)).collect())
    }
}
