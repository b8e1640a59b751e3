//! SSP 1.0 parameter sets (`.ssv`, System Structure Parameter Values) of a QUALITYRAIL
//! parameter file, under the FMU's own variable names.
//!
//! Names, units and the unit definitions come from the FMU's one variable table
//! ([`qualityrail_fmu::interface`], the table `modelDescription.xml` is generated from):
//! every variable of causality `parameter` that is a coefficient of the parameter file
//! ([`qualityrail_model::coefficients::coefficient`]) is written, with its value and the
//! variable's unit (none for a dimensionless variable). The FMU's own set-up parameters
//! that a parameter file does not hold (`slip_source`, `rolling_radius`,
//! `slip_relaxation_length` of the kinematic mode) are left out, so that applying a set
//! never resets how the master has configured the slip source. The file validates against the
//! SSP 1.0 `SystemStructureParameterValues.xsd`.

use anyhow::{anyhow, Result};
use fmi2_export::Causality;
use qualityrail_model::coefficients::coefficient;
use qualityrail_model::Params;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

/// Namespace of the SSP 1.0 parameter values (prefix `ssv`).
pub const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// Namespace of the SSP 1.0 common elements (prefix `ssc`).
pub const SSC_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";

/// One parameter of a set: FMU variable name, value (in `unit`) and unit (`None` for a
/// dimensionless variable).
#[derive(Clone, Debug, PartialEq)]
pub struct SsvParameter {
    /// The FMU variable's name, e.g. `dry.y1.at_reference`.
    pub name: String,
    /// Its value, in `unit`.
    pub value: f64,
    /// The FMU variable's unit (`N`, `m/s`, `m`), `None` if dimensionless.
    pub unit: Option<String>,
}

/// The FMU's coefficient parameters with their values in `params`, in the variable
/// table's order (set-up parameters without a coefficient are left out, see the module
/// documentation). Fails if a value is not finite.
pub fn parameters(params: &Params) -> Result<Vec<SsvParameter>> {
    qualityrail_fmu::interface()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(|v| coefficient(&v.name).map(|c| (v, c)))
        .map(|(v, c)| {
            let value = (c.get)(params);
            if !value.is_finite() {
                return Err(anyhow!("parameter '{}': value {value} is not finite", v.name));
            }
            Ok(SsvParameter { name: v.name.clone(), value, unit: v.unit.clone() })
        })
        .collect()
}

fn xml_err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("writing the SSV document: {e}")
}

/// The `.ssv` document (UTF-8 XML) of `params`, named `name` (the `ParameterSet`'s
/// `name` attribute), with `description` as its description.
pub fn ssv_document(params: &Params, name: &str, description: &str) -> Result<String> {
    let parameters = parameters(params)?;
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).map_err(xml_err)?;
    let tool = format!("qualityrail {}", env!("CARGO_PKG_VERSION"));
    let mut root = BytesStart::new("ssv:ParameterSet");
    root.push_attribute(("xmlns:ssv", SSV_NS));
    root.push_attribute(("xmlns:ssc", SSC_NS));
    root.push_attribute(("version", "1.0"));
    root.push_attribute(("name", name));
    root.push_attribute(("description", description));
    root.push_attribute(("generationTool", tool.as_str()));
    w.write_event(Event::Start(root)).map_err(xml_err)?;
    w.write_event(Event::Start(BytesStart::new("ssv:Parameters"))).map_err(xml_err)?;
    for p in &parameters {
        let mut e = BytesStart::new("ssv:Parameter");
        e.push_attribute(("name", p.name.as_str()));
        w.write_event(Event::Start(e)).map_err(xml_err)?;
        let mut real = BytesStart::new("ssv:Real");
        // Rust's shortest round-trip form: the value reads back bit for bit.
        let value = format!("{}", p.value);
        real.push_attribute(("value", value.as_str()));
        if let Some(u) = &p.unit {
            real.push_attribute(("unit", u.as_str()));
        }
        w.write_event(Event::Empty(real)).map_err(xml_err)?;
        w.write_event(Event::End(BytesEnd::new("ssv:Parameter"))).map_err(xml_err)?;
    }
    w.write_event(Event::End(BytesEnd::new("ssv:Parameters"))).map_err(xml_err)?;
    // The units the parameters use, defined as in the model description.
    let used: Vec<&str> = qualityrail_fmu::interface()
        .units
        .iter()
        .map(|u| u.name.as_str())
        .filter(|u| parameters.iter().any(|p| p.unit.as_deref() == Some(*u)))
        .collect();
    if !used.is_empty() {
        w.write_event(Event::Start(BytesStart::new("ssv:Units"))).map_err(xml_err)?;
        for u in qualityrail_fmu::interface().units.iter().filter(|u| used.contains(&u.name.as_str())) {
            let mut e = BytesStart::new("ssc:Unit");
            e.push_attribute(("name", u.name.as_str()));
            w.write_event(Event::Start(e)).map_err(xml_err)?;
            let mut b = BytesStart::new("ssc:BaseUnit");
            for (k, v) in [("kg", u.kg), ("m", u.m), ("s", u.s)] {
                if v != 0 {
                    b.push_attribute((k, v.to_string().as_str()));
                }
            }
            w.write_event(Event::Empty(b)).map_err(xml_err)?;
            w.write_event(Event::End(BytesEnd::new("ssc:Unit"))).map_err(xml_err)?;
        }
        w.write_event(Event::End(BytesEnd::new("ssv:Units"))).map_err(xml_err)?;
    }
    w.write_event(Event::End(BytesEnd::new("ssv:ParameterSet"))).map_err(xml_err)?;
    let mut text = String::from_utf8(w.into_inner()).map_err(xml_err)?;
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_coefficient_parameter_is_written_once_with_its_unit() {
        let params = Params::default_tyre();
        let doc = ssv_document(&params, "default", "test").unwrap();
        let parameters: Vec<_> = qualityrail_fmu::interface().variables.iter().filter(|v| v.causality == Causality::Parameter).collect();
        let coefficients = parameters.iter().filter(|v| coefficient(&v.name).is_some()).count();
        assert_eq!(doc.matches("<ssv:Parameter name=").count(), coefficients);
        // The kinematic mode's set-up parameters are the only ones without a coefficient.
        let setup: Vec<&str> = parameters.iter().filter(|v| coefficient(&v.name).is_none()).map(|v| v.name.as_str()).collect();
        assert_eq!(setup, ["slip_source", "rolling_radius", "slip_relaxation_length"]);
        assert!(!doc.contains("slip_source"));
        assert!(doc.contains(r#"<ssv:Parameter name="reference.load_N">"#));
        assert!(doc.contains(r#"<ssv:Real value="25500" unit="N"/>"#), "{doc}");
        assert!(doc.contains(r#"<ssv:Real value="0.15"/>"#));
        assert!(doc.contains(r#"<ssc:Unit name="m/s">"#));
    }
}
