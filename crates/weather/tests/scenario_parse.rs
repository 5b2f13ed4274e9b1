//! The compact scenario syntax: `t+3`, `p-50`, `t+2,p-35`, `none`, and clear errors.

use cropcrl_weather::scenario::{Scenario, ScenarioError};

fn parse(s: &str) -> Result<Scenario, ScenarioError> {
    s.parse()
}

#[test]
fn reads_the_documented_forms() {
    assert_eq!(
        parse("t+3").unwrap(),
        Scenario {
            dtemp_c: 3.0,
            rain_change_pct: 0.0
        }
    );
    assert_eq!(
        parse("p-50").unwrap(),
        Scenario {
            dtemp_c: 0.0,
            rain_change_pct: -50.0
        }
    );
    assert_eq!(
        parse("t+2,p-35").unwrap(),
        Scenario {
            dtemp_c: 2.0,
            rain_change_pct: -35.0
        }
    );
    assert_eq!(parse("p-35, t+2").unwrap(), parse("t+2,p-35").unwrap());
    assert_eq!(parse("none").unwrap(), Scenario::NONE);
    assert_eq!(parse("T-1.5").unwrap().dtemp_c, -1.5);
    assert_eq!(parse("p+20").unwrap().rain_multiplier(), 1.2);
    assert!((parse("p-35").unwrap().rain_multiplier() - 0.65).abs() < 1e-15);
}

#[test]
fn display_round_trips() {
    for text in ["t+2,p-35", "t+3", "p-50", "none", "t-1.5", "p+20"] {
        let s = parse(text).unwrap();
        assert_eq!(s.to_string(), text);
        assert_eq!(parse(&s.to_string()).unwrap(), s);
    }
}

#[test]
fn bad_inputs_say_what_is_wrong() {
    let cases: [(&str, &str); 9] = [
        ("t+x", "\"x\" is not a number"),
        ("p-150", "rain cannot fall by 150 %"),
        ("p-100", "rain cannot fall by 100 %"),
        ("q+1", "expected t<sign><°C> or p<sign><percent>"),
        ("t+1,t+2", "t is given twice"),
        ("t2", "the sign (+ or -) is required"),
        ("t+", "\"\" is not a number"),
        ("t+inf", "\"inf\" is not a number"),
        ("t+25", "within ±20 °C"),
    ];
    for (input, expected) in cases {
        let e = parse(input).expect_err(input).to_string();
        assert!(e.contains(expected), "{input}: {e}");
        assert!(
            input.is_empty() || e.contains(input.split(',').next_back().unwrap()),
            "{input}: {e}"
        );
    }
    assert_eq!(parse("  ").unwrap_err(), ScenarioError::Empty);
    assert!(matches!(
        parse("t+1,"),
        Err(ScenarioError::UnknownItem { .. })
    ));
    assert!(matches!(
        parse("t+1.2.3"),
        Err(ScenarioError::BadNumber { .. })
    ));
}

#[test]
fn scenarios_compose() {
    let a = parse("t+1,p-20").unwrap();
    let b = parse("t+2,p-50").unwrap();
    let c = a.then(&b);
    assert_eq!(c.dtemp_c, 3.0);
    assert!((c.rain_multiplier() - 0.4).abs() < 1e-12);
    assert_eq!(a.then(&Scenario::NONE), a);
}
