//! A message mirror's shape, as serde sees it: each field's name and ROS primitive type
//! (`uint16` for a `u16`), so that a test can check widths against a definition. Values are
//! not kept; a sequence's elements are not looked into (a default value has none).

use serde::ser::{self, Serialize};

#[derive(Debug, PartialEq)]
pub enum Shape {
    /// A number or bool, by its ROS name.
    Primitive(&'static str),
    Text,
    /// A sequence or fixed array.
    Sequence,
    /// A message: its fields in order.
    Struct(Vec<(String, Shape)>),
}

pub fn shape_of<T: Serialize>(value: &T) -> Shape {
    value.serialize(Shaper).unwrap_or_else(|e| panic!("no shape: {e}"))
}

#[derive(Debug)]
pub struct Unsupported(String);

impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Unsupported {}

impl ser::Error for Unsupported {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Unsupported(msg.to_string())
    }
}

struct Shaper;

/// The fields of a struct being shaped.
pub struct Fields(Vec<(String, Shape)>);

macro_rules! primitives {
    ($($method:ident: $t:ty => $name:literal),* $(,)?) => {
        $(fn $method(self, _: $t) -> Result<Shape, Unsupported> { Ok(Shape::Primitive($name)) })*
    };
}

macro_rules! unsupported {
    ($($method:ident($($arg:ty),*) -> $out:ty),* $(,)?) => {
        $(fn $method(self, $(_: $arg),*) -> Result<$out, Unsupported> {
            Err(Unsupported(format!("{} is no ROS type", stringify!($method))))
        })*
    };
}

impl ser::Serializer for Shaper {
    type Ok = Shape;
    type Error = Unsupported;
    type SerializeSeq = Sequence;
    type SerializeTuple = Sequence;
    type SerializeTupleStruct = ser::Impossible<Shape, Unsupported>;
    type SerializeTupleVariant = ser::Impossible<Shape, Unsupported>;
    type SerializeMap = ser::Impossible<Shape, Unsupported>;
    type SerializeStruct = Fields;
    type SerializeStructVariant = ser::Impossible<Shape, Unsupported>;

    primitives!(
        serialize_bool: bool => "bool",
        serialize_i8: i8 => "int8",
        serialize_i16: i16 => "int16",
        serialize_i32: i32 => "int32",
        serialize_i64: i64 => "int64",
        serialize_u8: u8 => "uint8",
        serialize_u16: u16 => "uint16",
        serialize_u32: u32 => "uint32",
        serialize_u64: u64 => "uint64",
        serialize_f32: f32 => "float32",
        serialize_f64: f64 => "float64",
    );

    fn serialize_str(self, _: &str) -> Result<Shape, Unsupported> {
        Ok(Shape::Text)
    }

    fn serialize_bytes(self, _: &[u8]) -> Result<Shape, Unsupported> {
        Ok(Shape::Sequence)
    }

    fn serialize_seq(self, _: Option<usize>) -> Result<Sequence, Unsupported> {
        Ok(Sequence)
    }

    fn serialize_tuple(self, _: usize) -> Result<Sequence, Unsupported> {
        Ok(Sequence)
    }

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Fields, Unsupported> {
        Ok(Fields(Vec::new()))
    }

    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, value: &T) -> Result<Shape, Unsupported> {
        value.serialize(self)
    }

    unsupported!(
        serialize_char(char) -> Shape,
        serialize_none() -> Shape,
        serialize_unit() -> Shape,
        serialize_unit_struct(&'static str) -> Shape,
        serialize_unit_variant(&'static str, u32, &'static str) -> Shape,
        serialize_tuple_struct(&'static str, usize) -> Self::SerializeTupleStruct,
        serialize_tuple_variant(&'static str, u32, &'static str, usize) -> Self::SerializeTupleVariant,
        serialize_map(Option<usize>) -> Self::SerializeMap,
        serialize_struct_variant(&'static str, u32, &'static str, usize) -> Self::SerializeStructVariant,
    );

    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> Result<Shape, Unsupported> {
        Err(Unsupported("an Option is no ROS type".into()))
    }

    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Shape, Unsupported> {
        Err(Unsupported("an enum is no ROS type".into()))
    }
}

pub struct Sequence;

impl ser::SerializeSeq for Sequence {
    type Ok = Shape;
    type Error = Unsupported;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, _: &T) -> Result<(), Unsupported> {
        Ok(())
    }
    fn end(self) -> Result<Shape, Unsupported> {
        Ok(Shape::Sequence)
    }
}

impl ser::SerializeTuple for Sequence {
    type Ok = Shape;
    type Error = Unsupported;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, _: &T) -> Result<(), Unsupported> {
        Ok(())
    }
    fn end(self) -> Result<Shape, Unsupported> {
        Ok(Shape::Sequence)
    }
}

impl ser::SerializeStruct for Fields {
    type Ok = Shape;
    type Error = Unsupported;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, name: &'static str, value: &T) -> Result<(), Unsupported> {
        self.0.push((name.to_string(), value.serialize(Shaper)?));
        Ok(())
    }
    fn end(self) -> Result<Shape, Unsupported> {
        Ok(Shape::Struct(self.0))
    }
}
