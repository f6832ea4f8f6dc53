//! The enums users type and files store name each variant once for the command line
//! (`clap::ValueEnum`) and once for files (serde); the two must agree, and parse back.

use serde::{de::DeserializeOwned, Serialize};
use uavsim::channel::ChannelMode;
use uavsim::mission::{Environment, HarvesterKind, Method, SmallScale};
use uavsim::named::Named;
use uavsim::sweep::spec::{PlotQuantity, Streams};
use uavsim::Scheme;

fn agree<
    T: Named + Serialize + DeserializeOwned + PartialEq + std::fmt::Debug + std::fmt::Display,
>() {
    assert!(!T::all().is_empty());
    for v in T::all() {
        let cli = v.to_possible_value().unwrap().get_name().to_string();
        let file = serde_json::to_value(v).unwrap();
        assert_eq!(file, serde_json::Value::String(cli.clone()), "{v:?}");
        assert_eq!(v.to_string(), cli);
        assert_eq!(T::from_name(&cli).as_ref(), Some(v));
        let back: T = serde_json::from_value(file).unwrap();
        assert_eq!(&back, v);
    }
    assert!(T::from_name("no-such-name").is_none());
}

#[test]
fn command_line_and_file_names_agree() {
    agree::<Scheme>();
    agree::<Method>();
    agree::<ChannelMode>();
    agree::<Environment>();
    agree::<SmallScale>();
    agree::<HarvesterKind>();
    agree::<Streams>();
    agree::<PlotQuantity>();
}

#[test]
fn names_are_the_documented_ones() {
    assert_eq!(Scheme::name_list(), "FUJ, GJT, WoJ");
    assert_eq!(Method::name_list(), "baseline, paper, eh-aware");
    assert_eq!(Scheme::Woj.name(), "WoJ");
    assert_eq!(format!("{:<5}|", Scheme::Fuj), "FUJ  |");
    assert_eq!(Scheme::from_name_ignore_case("woj"), Some(Scheme::Woj));
}
