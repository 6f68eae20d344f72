//! The FMU's variables, one table for the code and for `modelDescription.xml`
//! ([`model_description`]): each with its value reference, type, causality, start value
//! and unit (SI).

use std::fmt::Write as _;

/// The FMI type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
}

/// What a variable is to the importing tool.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// An input, set before each step (continuous).
    Input,
    /// An output, read after each step (continuous, calculated).
    Output,
    /// A parameter, fixed from the end of initialisation on.
    Parameter,
}

/// One variable of the FMU.
#[derive(Debug, Clone, Copy)]
pub struct Variable {
    /// Its name in the tools.
    pub name: &'static str,
    /// Its value reference (unique within its type).
    pub vr: u32,
    /// Its type.
    pub kind: VarType,
    /// Input, output or parameter.
    pub causality: Causality,
    /// Its start value (a Boolean's 0 or 1); outputs have none in the description.
    pub start: f64,
    /// Its unit (a name of the description's unit definitions), or "" for none.
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
}

/// The Real value references.
pub mod real {
    /// x_a: the command (input, m).
    pub const XA: u32 = 0;
    /// x: the piston's displacement (m).
    pub const X: u32 = 1;
    /// ẋ (m/s).
    pub const XDOT: u32 = 2;
    /// ẍ (m/s²).
    pub const XDDOT: u32 = 3;
    /// x_k: the backlash's output (m).
    pub const XK: u32 = 4;
    /// The air volume ratio v.
    pub const AIR_RATIO: u32 = 5;
    /// K (1/s).
    pub const K: u32 = 6;
    /// T (s).
    pub const T: u32 = 7;
    /// ζ.
    pub const ZETA: u32 = 8;
    /// h (m).
    pub const H: u32 = 9;
    /// x0 (m).
    pub const X0: u32 = 10;
    /// How many.
    pub const COUNT: usize = 11;
}

/// The Integer value references.
pub mod integer {
    /// The order (2 or 3).
    pub const ORDER: u32 = 0;
    /// The backlash at the release: 1 from below, 2 from above, 3 centred on x0.
    pub const INITIAL_BACKLASH: u32 = 1;
    /// How many.
    pub const COUNT: usize = 2;
}

/// The Boolean value references.
pub mod boolean {
    /// K, T and ζ as given rather than from the air ratio.
    pub const BY_HAND: u32 = 0;
    /// How many.
    pub const COUNT: usize = 1;
}

/// The paper's loop at v = 2 % by default, released from rest at x0 = 0.
pub const VARIABLES: [Variable; 14] = [
    var(
        "xa",
        real::XA,
        VarType::Real,
        Causality::Input,
        0.0,
        "m",
        "the command x_a, held over each step",
    ),
    var(
        "x",
        real::X,
        VarType::Real,
        Causality::Output,
        0.0,
        "m",
        "the piston's displacement x",
    ),
    var(
        "xdot",
        real::XDOT,
        VarType::Real,
        Causality::Output,
        0.0,
        "m/s",
        "the piston's velocity dx/dt",
    ),
    var(
        "xddot",
        real::XDDOT,
        VarType::Real,
        Causality::Output,
        0.0,
        "m/s2",
        "the piston's acceleration d2x/dt2",
    ),
    var(
        "xk",
        real::XK,
        VarType::Real,
        Causality::Output,
        0.0,
        "m",
        "the backlash's output x_k (the feedback)",
    ),
    var(
        "air_ratio",
        real::AIR_RATIO,
        VarType::Real,
        Causality::Parameter,
        0.02,
        "",
        "the air volume ratio v (a fraction): K, T and zeta from the paper's Table 1 formulas, unless by_hand",
    ),
    var(
        "K",
        real::K,
        VarType::Real,
        Causality::Parameter,
        1000.0,
        "1/s",
        "the open-loop gain K (by_hand)",
    ),
    var(
        "T",
        real::T,
        VarType::Real,
        Causality::Parameter,
        5.5e-4,
        "s",
        "the time constant T, T2 of the third order (by_hand)",
    ),
    var(
        "zeta",
        real::ZETA,
        VarType::Real,
        Causality::Parameter,
        0.24,
        "",
        "the damping ratio of the third order (by_hand)",
    ),
    var(
        "h",
        real::H,
        VarType::Real,
        Causality::Parameter,
        20e-6,
        "m",
        "the backlash's half-width h",
    ),
    var(
        "x0",
        real::X0,
        VarType::Real,
        Causality::Parameter,
        0.0,
        "m",
        "the initial displacement, from rest",
    ),
    var(
        "order",
        integer::ORDER,
        VarType::Integer,
        Causality::Parameter,
        3.0,
        "",
        "2: incompressible oil, K/(s(Ts+1)); 3: air in the oil, K/(s(T2^2 s^2 + 2 zeta T2 s + 1))",
    ),
    var(
        "initial_backlash",
        integer::INITIAL_BACKLASH,
        VarType::Integer,
        Causality::Parameter,
        1.0,
        "",
        "the backlash at the release: 1 arrived from below (x_k = x0 - h), 2 from above (x_k = x0 + h), 3 centred (x_k = x0)",
    ),
    var(
        "by_hand",
        boolean::BY_HAND,
        VarType::Boolean,
        Causality::Parameter,
        0.0,
        "",
        "K, T and zeta as given; otherwise from air_ratio and the paper's physical data",
    ),
];

#[allow(clippy::too_many_arguments)] // a table row
const fn var(
    name: &'static str,
    vr: u32,
    kind: VarType,
    causality: Causality,
    start: f64,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        vr,
        kind,
        causality,
        start,
        unit,
        description,
    }
}

/// The FMU's GUID: changes whenever the variables or the version change.
pub const GUID: &str = "{3c9a4c52-7b0e-4b8e-9d4f-5e1a2b6c8d01}";

/// The FMU's model identifier: the binary's name inside the FMU.
pub const MODEL_IDENTIFIER: &str = "hydroservo";

/// `modelDescription.xml` (FMI 2.0, Co-Simulation).
pub fn model_description() -> String {
    let mut out = String::new();
    let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        out,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="hydroservo" guid="{GUID}"
  description="A hydraulic positional servomechanism with hysteresis backlash and air in its oil: the linear element K/(s(Ts+1)) or K/(s(T2^2 s^2+2 zeta T2 s+1)) with a backlash of half-width h in its feedback path, advanced by the exact piecewise-linear method (every switching located inside the step)"
  author="hydroservo" version="{version}" generationTool="hydroservo-fmu {version}"
  variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        version = env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        out,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#
    );
    out.push_str("  <UnitDefinitions>\n");
    for (name, m, s) in [
        ("m", 1, 0),
        ("m/s", 1, -1),
        ("m/s2", 1, -2),
        ("s", 0, 1),
        ("1/s", 0, -1),
    ] {
        let mut base = String::new();
        if m != 0 {
            let _ = write!(base, r#" m="{m}""#);
        }
        if s != 0 {
            let _ = write!(base, r#" s="{s}""#);
        }
        let _ = writeln!(out, r#"    <Unit name="{name}"><BaseUnit{base}/></Unit>"#);
    }
    out.push_str("  </UnitDefinitions>\n");
    out.push_str(r#"  <DefaultExperiment startTime="0" stopTime="0.02" stepSize="1e-4"/>"#);
    out.push('\n');
    out.push_str("  <ModelVariables>\n");
    for v in &VARIABLES {
        let (causality, variability) = match (v.causality, v.kind) {
            (Causality::Input, _) => ("input", "continuous"),
            (Causality::Output, _) => ("output", "continuous"),
            (Causality::Parameter, _) => ("parameter", "fixed"),
        };
        let _ = writeln!(
            out,
            r#"    <ScalarVariable name="{}" valueReference="{}" causality="{causality}" variability="{variability}" description="{}">"#,
            v.name, v.vr, v.description
        );
        let unit = if v.unit.is_empty() {
            String::new()
        } else {
            format!(r#" unit="{}""#, v.unit)
        };
        let start = match (v.causality, v.kind) {
            (Causality::Output, _) => String::new(),
            (_, VarType::Real) => format!(r#" start="{:?}""#, v.start),
            (_, VarType::Integer) => format!(r#" start="{}""#, v.start as i64),
            (_, VarType::Boolean) => format!(r#" start="{}""#, v.start != 0.0),
        };
        let tag = match v.kind {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
        };
        let unit = if v.kind == VarType::Real {
            unit
        } else {
            String::new()
        };
        let _ = writeln!(out, "      <{tag}{unit}{start}/>");
        out.push_str("    </ScalarVariable>\n");
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let outputs: Vec<usize> = (VARIABLES.iter().enumerate())
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    for i in &outputs {
        let _ = writeln!(out, r#"      <Unknown index="{i}"/>"#);
    }
    out.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in &outputs {
        let _ = writeln!(out, r#"      <Unknown index="{i}"/>"#);
    }
    out.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: value references are unique within each type, and dense from 0, as the
    /// instance's arrays index them.
    #[test]
    fn value_references_are_dense_and_unique() {
        for (kind, count) in [
            (VarType::Real, real::COUNT),
            (VarType::Integer, integer::COUNT),
            (VarType::Boolean, boolean::COUNT),
        ] {
            let mut vrs: Vec<u32> = (VARIABLES.iter())
                .filter(|v| v.kind == kind)
                .map(|v| v.vr)
                .collect();
            vrs.sort_unstable();
            assert_eq!(vrs, (0..count as u32).collect::<Vec<_>>(), "{kind:?}");
        }
    }

    #[test]
    fn the_description_lists_every_variable_once() {
        let xml = model_description();
        for v in &VARIABLES {
            assert_eq!(
                xml.matches(&format!(r#"name="{}""#, v.name)).count(),
                1,
                "{}",
                v.name
            );
        }
        assert_eq!(xml.matches("<Unknown").count(), 8);
        assert!(xml.contains(r#"canInterpolateInputs="false""#));
    }
}
