//! Parameters: declared with a type in the pipeline, given a value by `default` or `--set`.

use std::path::Path;

use crate::error::InputError;
use crate::yaml::LocationIndex;

use super::spec::{Literal, OrderedMap, Param, ParamKind, ParamScalar, ParamSpec, is_identifier};

/// Where a parameter's value came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    Default,
    CommandLine,
}

#[derive(Debug, Clone)]
pub struct ResolvedParam {
    pub name: String,
    pub kind: ParamKind,
    pub value: Literal,
    pub source: Source,
    pub doc: Option<String>,
}

/// The parameters' values, with the file coordinates to report problems at.
#[derive(Debug, Clone)]
pub struct Params {
    pub list: Vec<ResolvedParam>,
}

impl Params {
    /// Types the defaults, applies `--set name=value` overrides and checks bounds.
    pub fn resolve(
        file: &Path,
        index: &LocationIndex,
        specs: &OrderedMap<ParamSpec>,
        overrides: &[(String, String)],
        errors: &mut Vec<InputError>,
    ) -> Params {
        let mut list = Vec::new();
        for (name, spec) in specs.iter() {
            let path = format!("params.{name}");
            if !is_identifier(name) {
                errors.push(
                    InputError::new(file, &path, "a parameter name is a lower-case identifier ([a-z_][a-z0-9_]*)")
                        .at(index.locate(&path)),
                );
                continue;
            }
            let set: Vec<&(String, String)> = overrides.iter().filter(|(k, _)| k == name).collect();
            let (value, source) = match set.last() {
                Some((_, text)) => match parse_text(spec.kind, text, spec.default.as_ref() == Some(&Literal::Null)) {
                    Some(v) => (Some(v), Source::CommandLine),
                    None => {
                        errors.push(
                            InputError::new(
                                file,
                                &path,
                                format!(
                                    "--set {name}={text}: expected {}{}",
                                    expected(spec.kind),
                                    if spec.default.as_ref() == Some(&Literal::Null) { " or null" } else { "" }
                                ),
                            )
                            .with_value(text)
                            .at(index.locate(&path)),
                        );
                        continue;
                    }
                },
                None => match &spec.default {
                    Some(literal) => match coerce(spec.kind, literal) {
                        Some(v) => (Some(v), Source::Default),
                        None => {
                            let p = format!("{path}.default");
                            errors.push(
                                InputError::new(
                                    file,
                                    &p,
                                    format!("expected {} (the parameter's type)", expected(spec.kind)),
                                )
                                .with_value(literal)
                                .at(index.locate(&p)),
                            );
                            continue;
                        }
                    },
                    None => (None, Source::Default),
                },
            };
            let Some(value) = value else {
                errors.push(
                    InputError::new(
                        file,
                        &path,
                        format!("the parameter has no default: give it with --set {name}=..."),
                    )
                    .at(index.locate(&path)),
                );
                continue;
            };
            if let Some(x) = number(&value) {
                let from = if source == Source::CommandLine { format!("--set {name}: ") } else { String::new() };
                if let Some(min) = spec.min
                    && x < min
                {
                    errors.push(
                        InputError::new(file, &path, format!("{from}must be at least {min}"))
                            .with_value(&value)
                            .at(index.locate(&path)),
                    );
                    continue;
                }
                if let Some(max) = spec.max
                    && x > max
                {
                    errors.push(
                        InputError::new(file, &path, format!("{from}must be at most {max}"))
                            .with_value(&value)
                            .at(index.locate(&path)),
                    );
                    continue;
                }
            }
            list.push(ResolvedParam { name: name.clone(), kind: spec.kind, value, source, doc: spec.doc.clone() });
        }
        for (key, value) in overrides {
            if specs.get(key).is_none() {
                let known: Vec<&str> = specs.iter().map(|(k, _)| k.as_str()).collect();
                errors.push(
                    InputError::new(
                        file,
                        "params",
                        format!(
                            "--set {key}={value}: the pipeline has no parameter `{key}` (it has: {})",
                            known.join(", ")
                        ),
                    )
                    .at(index.locate("params")),
                );
            }
        }
        Params { list }
    }

    pub fn get(&self, name: &str) -> Option<&ResolvedParam> {
        self.list.iter().find(|p| p.name == name)
    }

    /// The value of a step field, `None` when it refers to a parameter left null.
    pub fn value<T: ParamScalar>(
        &self,
        file: &Path,
        index: &LocationIndex,
        path: &str,
        param: &Param<T>,
    ) -> Result<Option<T>, InputError> {
        match param {
            Param::Value(v) => Ok(Some(v.clone())),
            Param::Ref(name) => {
                let resolved = self.get(name).ok_or_else(|| {
                    InputError::new(file, path, format!("unknown parameter `${name}` (declare it under params)"))
                        .at(index.locate(path))
                })?;
                if resolved.value == Literal::Null {
                    return Ok(None);
                }
                T::from_literal(&resolved.value).map(Some).ok_or_else(|| {
                    InputError::new(
                        file,
                        path,
                        format!(
                            "parameter `${name}` is a {} ({}), but this field needs {}",
                            resolved.kind.name(),
                            resolved.value,
                            T::EXPECTED
                        ),
                    )
                    .at(index.locate(path))
                })
            }
        }
    }

    /// Like [`Params::value`] for a field that must have a value.
    pub fn required<T: ParamScalar>(
        &self,
        file: &Path,
        index: &LocationIndex,
        path: &str,
        param: &Param<T>,
    ) -> Result<T, InputError> {
        self.value(file, index, path, param)?.ok_or_else(|| {
            InputError::new(file, path, format!("{} is null, but this field needs {}", describe(param), T::EXPECTED))
                .at(index.locate(path))
        })
    }

    /// Replaces `${name}` in SQL text by the parameter's value (strings quoted for SQL).
    pub fn substitute(&self, text: &str) -> Result<String, String> {
        let mut out = String::with_capacity(text.len());
        let mut rest = text;
        while let Some(start) = rest.find("${") {
            out.push_str(&rest[..start]);
            let after = &rest[start + 2..];
            let end = after.find('}').ok_or_else(|| "unclosed `${` in the query".to_string())?;
            let name = &after[..end];
            let param = self.get(name).ok_or_else(|| format!("unknown parameter `${{{name}}}` in the query"))?;
            out.push_str(&match &param.value {
                Literal::Null => "NULL".to_string(),
                Literal::Bool(b) => b.to_string(),
                Literal::Int(i) => i.to_string(),
                Literal::Float(x) => format!("{x:?}"),
                Literal::Str(s) => format!("'{}'", s.replace('\'', "''")),
            });
            rest = &after[end + 1..];
        }
        out.push_str(rest);
        Ok(out)
    }
}

fn describe<T>(param: &Param<T>) -> String {
    match param {
        Param::Ref(name) => format!("parameter `${name}`"),
        Param::Value(_) => "the value".to_string(),
    }
}

fn expected(kind: ParamKind) -> &'static str {
    match kind {
        ParamKind::Float => "a number",
        ParamKind::Int => "an integer",
        ParamKind::Bool => "true or false",
        ParamKind::String => "a string",
    }
}

fn number(value: &Literal) -> Option<f64> {
    match *value {
        Literal::Float(x) => Some(x),
        Literal::Int(i) => Some(i as f64),
        _ => None,
    }
}

/// A default as written, typed by the parameter's declared kind.
fn coerce(kind: ParamKind, literal: &Literal) -> Option<Literal> {
    match (kind, literal) {
        (_, Literal::Null) => Some(Literal::Null),
        (ParamKind::Float, Literal::Float(x)) if x.is_finite() => Some(Literal::Float(*x)),
        (ParamKind::Float, Literal::Int(i)) => Some(Literal::Float(*i as f64)),
        (ParamKind::Int, Literal::Int(i)) => Some(Literal::Int(*i)),
        (ParamKind::Bool, Literal::Bool(b)) => Some(Literal::Bool(*b)),
        (ParamKind::String, Literal::Str(s)) => Some(Literal::Str(s.clone())),
        _ => None,
    }
}

/// A `--set` value typed by the parameter's kind.
fn parse_text(kind: ParamKind, text: &str, nullable: bool) -> Option<Literal> {
    let t = text.trim();
    if nullable && matches!(t, "null" | "~") {
        return Some(Literal::Null);
    }
    match kind {
        ParamKind::Float => t.parse::<f64>().ok().filter(|x| x.is_finite()).map(Literal::Float),
        ParamKind::Int => t.parse::<i64>().ok().map(Literal::Int),
        ParamKind::Bool => match t {
            "true" => Some(Literal::Bool(true)),
            "false" => Some(Literal::Bool(false)),
            _ => None,
        },
        ParamKind::String => Some(Literal::Str(text.to_string())),
    }
}
