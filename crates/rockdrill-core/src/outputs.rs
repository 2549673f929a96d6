//! What a run reports, declared once as the parameters are ([`crate::params`]): each blow
//! field, steady metric and time-series column with its SI unit, the key and unit people and
//! JSON read it in, and its meaning. One declaration gives the struct, its metadata table (which
//! every front end derives from: the Python metrics, the rig summaries, the CLI tables, the
//! README's output table) and its values in the table's order.

/// Metadata of one output. Values are SI inside; `key` and `display_unit` are what people and
/// JSON read (`display value = SI value * factor`).
#[derive(Debug, Clone, Copy)]
pub struct OutputSpec {
    /// The SI name (the Rust field; unit in the name).
    pub name: &'static str,
    /// SI unit of the value (pint syntax).
    pub unit: &'static str,
    /// Table column or JSON key (display unit in the name).
    pub key: &'static str,
    pub display_unit: &'static str,
    pub factor: f64,
    /// How a table shows the display value (Python format syntax).
    pub format: &'static str,
    /// Short label for tables.
    pub label: &'static str,
    pub description: &'static str,
}

/// `outputs! { #[derive(..)] pub struct Name in SPECS [ extra: Type; ... ] { field: type,
/// "SI unit" => "key", "display unit" * factor, "format", "label"; "meaning" ... } }`: the struct
/// (the extra fields first, not outputs), `SPECS` and `Name::values()` (SI, in `SPECS` order).
macro_rules! outputs {
    ($(#[$meta:meta])* pub struct $name:ident in $specs:ident [ $( $xfield:ident : $xty:ty ; )* ] {
        $( $field:ident : $ty:ty, $unit:literal => $key:literal, $disp:literal * $factor:literal,
           $fmt:literal, $label:literal ; $desc:literal )*
    }) => {
        $(#[$meta])*
        pub struct $name { $( pub $xfield: $xty, )* $( #[doc = $desc] pub $field: $ty, )* }

        /// Every output of the struct, in declaration order.
        pub static $specs: &[$crate::outputs::OutputSpec] = &[ $( $crate::outputs::OutputSpec {
            name: stringify!($field), unit: $unit, key: $key, display_unit: $disp, factor: $factor,
            format: $fmt, label: $label, description: $desc,
        }, )* ];

        impl $name {
            /// SI values in the order of the specs.
            #[allow(clippy::unnecessary_cast)]
            pub fn values(&self) -> Vec<f64> { vec![ $( self.$field as f64, )* ] }
        }
    };
}
pub(crate) use outputs;

/// The kind of an energy term of the audit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnergyKind {
    Input,
    Loss,
    Storage,
}

/// `power_terms! { NAME = "key", Kind; "meaning" ... }`: the index constant of each power term
/// the model integrates (`powers[RELIEF_VALVE]`), `N_POWERS` and `POWER_TERMS` (key, kind,
/// meaning) in index order.
macro_rules! power_terms {
    ($( $id:ident = $key:literal, $kind:ident ; $desc:literal )*) => {
        #[allow(non_camel_case_types, clippy::upper_case_acronyms, dead_code)]
        #[repr(usize)]
        enum PowerIndex { $( $id, )* Count }
        $( #[doc = $desc] pub const $id: usize = PowerIndex::$id as usize; )*
        pub const N_POWERS: usize = PowerIndex::Count as usize;
        /// (key, kind, meaning) of every power term, by index.
        pub const POWER_TERMS: [(&str, $crate::outputs::EnergyKind, &str); N_POWERS] =
            [ $( ($key, $crate::outputs::EnergyKind::$kind, $desc), )* ];
    };
}
pub(crate) use power_terms;
