//! The shareable link: what a URL fragment (or query) names, read and written in one
//! place. A link states a scenario ([`Settings`], SI units, as the command-line tool takes
//! them) and the view it is shown in (the tab and the analysis view).
//!
//! Keys: `order h v x0 start manual k t zeta method dt rk4 duration command` for the
//! settings (`command` a spec: `step:A`, `ramp:R`, `sine:A:F`, SI units),
//! `tab`, `view`, `axes` and `mode` (`live` or `instant`) for the view, `listen` (`x` or
//! `z`: Listen on, hearing that quantity; the page's sound still waits for a press in it)
//! and `slowing` (1 to 1000, with `listen`) for the sound. Every number is
//! written in Rust's shortest round-trip form, so a link read back gives exactly the same
//! settings.
//!
//! Two readings:
//! - [`Settings::from_query`] is strict: the first unknown key, duplicate, bad value or
//!   invalid scenario is an error (the contract of the settings' codec).
//! - [`Link::open`] is what the app does with a link it is given: it keeps every key it
//!   can read and names the others, so that a link made by a newer version (with keys this
//!   one does not know) still opens its scenario.

use super::choice::{AnalysisView, PhaseAxes, Tab, ViewMode};
use super::settings::{Integrator, Settings, StartBacklash};
use crate::sound::{MAX_SPEED, Signal};
use hydroservo_sim::command::CommandError;
use hydroservo_sim::{Command, Order, Rk4Backlash, SimError};

/// The link values of the tabs (`tab=`).
const TAB_KEYS: [(&str, Tab); 6] = [
    ("both", Tab::Both),
    ("time", Tab::Time),
    ("phase", Tab::Phase),
    ("projections", Tab::Projections),
    ("analysis", Tab::Analysis),
    ("motion", Tab::Motion),
];

/// The link values of the phase views' axes (`axes=`).
const AXES_KEYS: [(&str, PhaseAxes); 2] =
    [("paper", PhaseAxes::Paper), ("literal", PhaseAxes::Literal)];

/// The link values of the analysis views (`view=`).
const VIEW_KEYS: [(&str, AnalysisView); 6] = [
    ("paper", AnalysisView::Paper),
    ("map", AnalysisView::Map),
    ("sweeps", AnalysisView::Sweeps),
    ("describing", AnalysisView::Describing),
    ("bode", AnalysisView::Bode),
    ("fit", AnalysisView::Fit),
];

/// The link values of the view modes (`mode=`).
const MODE_KEYS: [(&str, ViewMode); 2] = [("live", ViewMode::Live), ("instant", ViewMode::Instant)];

/// The value of `key` in a link table.
fn from_key<T: Copy>(table: &[(&str, T)], key: &str) -> Option<T> {
    table.iter().find(|(k, _)| *k == key).map(|(_, t)| *t)
}

/// The link value of `t` in a link table (every variant has one).
fn key_of<T: Copy + PartialEq>(table: &[(&'static str, T)], t: T) -> &'static str {
    table.iter().find(|(_, v)| *v == t).map_or("", |(k, _)| *k)
}

impl Tab {
    /// The tab's link value (`tab=time`).
    pub fn key(self) -> &'static str {
        key_of(&TAB_KEYS, self)
    }
}

impl AnalysisView {
    /// The view's link value (`view=map`).
    pub fn key(self) -> &'static str {
        key_of(&VIEW_KEYS, self)
    }
}

/// A part of a link that could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkError {
    /// A key the app does not know.
    #[error("unknown setting “{0}” in the link")]
    UnknownKey(String),
    /// A key given twice.
    #[error("setting “{0}” appears twice in the link")]
    Duplicate(String),
    /// A value that is not a number or not one of the choices.
    #[error("setting “{key}” has the value “{value}”, expected {expected}")]
    BadValue {
        /// The key.
        key: String,
        /// The value as written.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// The values are numbers but the scenario is invalid.
    #[error("the link's scenario is invalid: {0}")]
    Invalid(#[from] SimError),
    /// A readable key left out because, with the others, it makes the scenario invalid.
    #[error("setting “{key}” is left out: {reason}")]
    LeftOut {
        /// The key.
        key: String,
        /// Why the scenario is invalid with it.
        reason: SimError,
    },
}

/// The keys of the settings.
const SETTING_KEYS: [&str; 14] = [
    "order", "h", "v", "x0", "start", "manual", "k", "t", "zeta", "method", "dt", "rk4",
    "duration", "command",
];

fn start_key(s: StartBacklash) -> &'static str {
    match s {
        StartBacklash::FromBelow => "below",
        StartBacklash::FromAbove => "above",
        StartBacklash::Centred => "centred",
    }
}

impl Settings {
    /// The settings as a URL query (`order=3&h=2e-5&v=0.02&x0=5e-5…`), SI units. Every
    /// number is written in Rust's shortest round-trip form, so
    /// [`Self::from_query`] gives back exactly the same settings (the physical data are
    /// not part of a link: a link states a scenario of the paper's servomechanism).
    pub fn to_query(&self) -> String {
        let mut q = form_urlencoded::Serializer::new(String::new());
        q.append_pair("order", &self.order.number().to_string());
        q.append_pair("h", &self.h.to_string());
        q.append_pair("v", &self.v.to_string());
        q.append_pair("x0", &self.x0.to_string());
        q.append_pair("start", start_key(self.start));
        if self.manual_plant {
            q.append_pair("manual", "1");
            q.append_pair("k", &self.gain.to_string());
            q.append_pair("t", &self.time_constant.to_string());
            q.append_pair("zeta", &self.zeta.to_string());
        }
        match self.integrator {
            Integrator::Exact => {
                q.append_pair("method", "exact");
            }
            Integrator::Rk4 => {
                q.append_pair("method", "rk4");
                q.append_pair("dt", &self.dt.to_string());
                q.append_pair(
                    "rk4",
                    match self.rk4_backlash {
                        Rk4Backlash::Clamp => "clamp",
                        Rk4Backlash::Hold => "hold",
                    },
                );
            }
        }
        q.append_pair("duration", &self.duration.to_string());
        // Written only when there is one: a link without a command is a release, as
        // before commands were.
        if self.command != Command::None {
            q.append_pair("command", &self.command.spec());
        }
        q.finish()
    }

    /// Reads a URL query or fragment (with or without its leading `?` or `#`). Keys not
    /// given keep the values of `base`. Any unknown key, duplicate, unreadable value or
    /// invalid scenario is an error that names it.
    pub fn from_query(query: &str, base: &Settings) -> Result<Settings, LinkError> {
        let mut s = *base;
        let mut seen: Vec<String> = Vec::new();
        for (key, value) in pairs(query) {
            if !SETTING_KEYS.contains(&key.as_str()) {
                return Err(LinkError::UnknownKey(key));
            }
            if seen.contains(&key) {
                return Err(LinkError::Duplicate(key));
            }
            s.apply_pair(&key, &value)?;
            seen.push(key);
        }
        Ok(s.validated()?)
    }

    /// Sets the field that `key` names from its link value (not validated as a whole).
    fn apply_pair(&mut self, key: &str, value: &str) -> Result<(), LinkError> {
        let bad = |expected: &'static str| LinkError::BadValue {
            key: key.to_owned(),
            value: value.to_owned(),
            expected,
        };
        let num = || {
            value
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad("a finite number (SI units)"))
        };
        match key {
            "order" => {
                self.order = match value {
                    "2" => Order::Second,
                    "3" => Order::Third,
                    _ => return Err(bad("2 or 3")),
                }
            }
            "h" => self.h = num()?,
            "v" => self.v = num()?,
            "x0" => self.x0 = num()?,
            "start" => {
                self.start = StartBacklash::ALL
                    .into_iter()
                    .find(|c| start_key(*c) == value)
                    .ok_or_else(|| bad("below, above or centred"))?;
            }
            "manual" => {
                self.manual_plant = match value {
                    "1" | "true" => true,
                    "0" | "false" => false,
                    _ => return Err(bad("1 or 0")),
                }
            }
            "k" => self.gain = num()?,
            "t" => self.time_constant = num()?,
            "zeta" => self.zeta = num()?,
            "method" => {
                self.integrator = match value {
                    "exact" => Integrator::Exact,
                    "rk4" => Integrator::Rk4,
                    _ => return Err(bad("exact or rk4")),
                }
            }
            "dt" => self.dt = num()?,
            "rk4" => {
                self.rk4_backlash = match value {
                    "clamp" => Rk4Backlash::Clamp,
                    "hold" => Rk4Backlash::Hold,
                    _ => return Err(bad("clamp or hold")),
                }
            }
            "duration" => self.duration = num()?,
            "command" => {
                self.command = Command::parse(value).map_err(|e| LinkError::BadValue {
                    key: key.to_owned(),
                    value: value.to_owned(),
                    expected: match e {
                        CommandError::Invalid(_) => {
                            "a command within range: |A| ≤ 10 m, |R| ≤ 100 m/s, 0 < f ≤ 1 MHz"
                        }
                        _ => "none, step:A, ramp:R or sine:A:F (SI units)",
                    },
                })?;
            }
            _ => return Err(LinkError::UnknownKey(key.to_owned())),
        }
        Ok(())
    }
}

/// The key–value pairs of a query or fragment (leading `?` or `#` ignored), values
/// trimmed.
fn pairs(text: &str) -> impl Iterator<Item = (String, String)> + '_ {
    let text = text.trim_start_matches(['?', '#']);
    form_urlencoded::parse(text.as_bytes()).map(|(k, v)| (k.into_owned(), v.trim().to_owned()))
}

/// Everything a link names: the scenario and the view it is shown in.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Link {
    /// The scenario.
    pub settings: Settings,
    /// The tab shown.
    pub tab: Tab,
    /// The analysis view (shown when the tab is [`Tab::Analysis`]).
    pub view: AnalysisView,
    /// The phase views' axes.
    pub axes: PhaseAxes,
    /// Live or instant.
    pub mode: ViewMode,
    /// Listen on, with what is heard and the slowing (`listen=x|z`, `slowing=S`); `None`:
    /// off.
    pub listen: Option<(Signal, f64)>,
}

/// A link as the app opened it: what could be read, and what could not.
#[derive(Debug, Clone, PartialEq)]
pub struct Opened {
    /// The link with every readable key applied.
    pub link: Link,
    /// The keys that could not be used, each with its reason, in link order.
    pub refused: Vec<LinkError>,
}

impl Opened {
    /// The notice to show when part of the link could not be used.
    pub fn notice(&self) -> Option<String> {
        if self.refused.is_empty() {
            return None;
        }
        let why: Vec<String> = self.refused.iter().map(ToString::to_string).collect();
        Some(format!(
            "The link could not be used in full ({}); the rest of it is loaded.",
            why.join("; ")
        ))
    }
}

impl Link {
    /// The link as a URL fragment without the `#`: the settings, then `tab` unless it is
    /// the default, `view` when the tab is the analysis one, and `axes` unless they are
    /// the paper's.
    pub fn to_fragment(&self) -> String {
        let mut link = self.settings.to_query();
        if self.tab != Tab::Both {
            link.push_str("&tab=");
            link.push_str(self.tab.key());
            if self.tab == Tab::Analysis {
                link.push_str("&view=");
                link.push_str(self.view.key());
            }
        }
        if self.axes != PhaseAxes::Paper {
            link.push_str("&axes=");
            link.push_str(key_of(&AXES_KEYS, self.axes));
        }
        if self.mode != ViewMode::Live {
            link.push_str("&mode=");
            link.push_str(key_of(&MODE_KEYS, self.mode));
        }
        if let Some((quantity, slowing)) = self.listen {
            link.push_str("&listen=");
            link.push_str(quantity.name());
            if slowing != 1.0 {
                link.push_str("&slowing=");
                link.push_str(&slowing.to_string());
            }
        }
        link
    }

    /// Reads a link strictly: an unknown key, a duplicate, a bad value or an invalid
    /// scenario is an error. Keys not given keep the values of `base`.
    pub fn parse(text: &str, base: &Link) -> Result<Link, LinkError> {
        let opened = Self::open(text, base);
        match opened.refused.into_iter().next() {
            Some(e) => Err(e),
            None => Ok(opened.link),
        }
    }

    /// Reads a link as the app opens it: every key that can be read is applied over
    /// `base`; an unknown key, a duplicate (the first is kept) or an unreadable value is
    /// refused and named. If the readable settings make an invalid scenario together, the
    /// fewest keys found that make it valid are left out and named ([`LinkError::LeftOut`]).
    pub fn open(text: &str, base: &Link) -> Opened {
        let mut link = *base;
        let mut refused = Vec::new();
        let mut seen: Vec<String> = Vec::new();
        // The settings' readable pairs, in link order, applied over the base below.
        let mut applied: Vec<(String, String)> = Vec::new();
        // A slowing applies to the listen the whole link sets, whatever their order.
        let mut slowing = None;
        for (key, value) in pairs(text) {
            if seen.contains(&key) {
                refused.push(LinkError::Duplicate(key));
                continue;
            }
            seen.push(key.clone());
            let bad = |expected: &'static str| LinkError::BadValue {
                key: key.clone(),
                value: value.clone(),
                expected,
            };
            match key.as_str() {
                "tab" => match from_key(&TAB_KEYS, &value) {
                    Some(t) => link.tab = t,
                    None => refused.push(bad("both, time, phase, projections, analysis or motion")),
                },
                "axes" => match from_key(&AXES_KEYS, &value) {
                    Some(a) => link.axes = a,
                    None => refused.push(bad("paper or literal")),
                },
                "view" => match from_key(&VIEW_KEYS, &value) {
                    Some(v) => link.view = v,
                    None => refused.push(bad("paper, map, sweeps or describing")),
                },
                "mode" => match from_key(&MODE_KEYS, &value) {
                    Some(m) => link.mode = m,
                    None => refused.push(bad("live or instant")),
                },
                "listen" => match value.as_str() {
                    "x" | "z" => {
                        let quantity = Signal::parse(&value).unwrap_or_default();
                        link.listen = Some((quantity, link.listen.map_or(1.0, |l| l.1)));
                    }
                    "0" | "off" => link.listen = None,
                    _ => refused.push(bad("x, z or off")),
                },
                "slowing" => match value.parse::<f64>() {
                    Ok(s) if s.is_finite() && (1.0..=MAX_SPEED).contains(&s) => {
                        slowing = Some(s);
                    }
                    _ => refused.push(bad("a slowing factor from 1 to 1000")),
                },
                k if SETTING_KEYS.contains(&k) => {
                    let mut probe = base.settings;
                    match probe.apply_pair(&key, &value) {
                        Ok(()) => applied.push((key, value)),
                        Err(e) => refused.push(e),
                    }
                }
                _ => refused.push(LinkError::UnknownKey(key)),
            }
        }
        if let Some(s) = slowing {
            match &mut link.listen {
                Some(l) => l.1 = s,
                None => refused.push(LinkError::BadValue {
                    key: "slowing".to_owned(),
                    value: s.to_string(),
                    expected: "a slowing with listen=x or listen=z",
                }),
            }
        }
        let (settings, left_out) = valid_subset(&base.settings, applied);
        link.settings = settings;
        refused.extend(left_out);
        Opened { link, refused }
    }
}

/// `pairs` applied over `base`, leaving out the fewest keys found that make the settings
/// valid: while they are invalid, the last key whose removal alone makes them valid is
/// left out (or else the last one, and the search goes on). The last first: a link lists
/// the scenario (order, h, v, x0, the plant) before the integrator and the duration, so
/// the scenario is what is kept. `base` must be valid.
fn valid_subset(base: &Settings, mut pairs: Vec<(String, String)>) -> (Settings, Vec<LinkError>) {
    let build = |pairs: &[(String, String)]| {
        let mut s = *base;
        for (k, v) in pairs {
            // Each pair was read once already: it applies.
            s.apply_pair(k, v).ok();
        }
        s.validated()
    };
    let mut left_out = Vec::new();
    loop {
        let reason = match build(&pairs) {
            Ok(s) => return (s, left_out),
            Err(e) => e,
        };
        let Some(last) = pairs.len().checked_sub(1) else {
            // Nothing left to leave out: the base itself (valid by contract) or, were it
            // not, the defaults.
            return (base.validated().unwrap_or_default(), left_out);
        };
        let fix = (0..pairs.len()).rev().find(|&i| {
            let mut fewer = pairs.clone();
            fewer.remove(i);
            build(&fewer).is_ok()
        });
        let (key, _) = pairs.remove(fix.unwrap_or(last));
        left_out.push(LinkError::LeftOut { key, reason });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Contract: a link keeps the keys it can read and names the others.
    #[test]
    fn open_keeps_what_it_can_read() {
        let base = Link::default();
        let o = Link::open("h=3e-5&colour=red&x0=abc&tab=time&lesson=2", &base);
        assert_eq!(o.link.settings.h, 3e-5);
        assert_eq!(o.link.settings.x0, base.settings.x0);
        assert_eq!(o.link.tab, Tab::Time);
        let named: Vec<String> = o.refused.iter().map(ToString::to_string).collect();
        assert_eq!(o.refused.len(), 3, "{named:?}");
        assert!(
            named[0].contains("colour") && named[1].contains("x0"),
            "{named:?}"
        );
        assert!(named[2].contains("lesson"), "{named:?}");
        assert!(o.notice().is_some_and(|n| n.contains("colour")));
        assert_eq!(Link::open(&o.link.to_fragment(), &base).refused, vec![]);
    }

    /// Contract: settings readable one by one but invalid together lose the key that
    /// makes them invalid, named with the reason, and keep the rest.
    #[test]
    fn open_leaves_out_a_conflicting_key() {
        let base = Link::default();
        // A 40 µs RK4 step is valid alone, but not with T = 10 µs (it must stay below
        // T/2), nor is the default step: the scenario is kept, the integrator left out.
        let o = Link::open("manual=1&t=1e-5&method=rk4&dt=4e-5&h=3e-5", &base);
        let s = o.link.settings;
        assert!(s.validated().is_ok());
        assert_eq!((s.h, s.time_constant, s.manual_plant), (3e-5, 1e-5, true));
        assert_eq!(s.integrator, Integrator::Exact);
        assert_eq!(o.refused.len(), 1, "{:?}", o.refused);
        assert!(
            matches!(&o.refused[0], LinkError::LeftOut { key, .. } if key == "method"),
            "{:?}",
            o.refused
        );
    }

    /// Contract: the strict reading refuses what the lenient one names.
    #[test]
    fn parse_is_strict() {
        let base = Link::default();
        assert!(Link::parse("h=1e-5&view=nowhere", &base).is_err());
        assert!(Link::parse("h=1e-5&h=2e-5", &base).is_err());
        let l = Link::parse("#h=1e-5&tab=analysis&view=map", &base).expect("a good link");
        assert_eq!(
            (l.tab, l.view, l.settings.h),
            (Tab::Analysis, AnalysisView::Map, 1e-5)
        );
        assert_eq!(Link::parse(&l.to_fragment(), &base), Ok(l));
    }

    /// Contract: `mode=instant` opens the instant view and is written back; the live view
    /// (the default) is not written; another value is refused by name.
    #[test]
    fn the_mode_is_a_link_key() {
        let base = Link::default();
        let l = Link::parse("order=3&mode=instant", &base).expect("a good link");
        assert_eq!(l.mode, ViewMode::Instant);
        assert!(
            l.to_fragment().ends_with("&mode=instant"),
            "{}",
            l.to_fragment()
        );
        assert_eq!(Link::parse(&l.to_fragment(), &base), Ok(l));
        let live = Link::parse("order=3&mode=live", &base).expect("a good link");
        assert_eq!(live.mode, ViewMode::Live);
        assert!(!live.to_fragment().contains("mode"));
        let o = Link::open("order=3&mode=fast", &base);
        assert_eq!(o.link.mode, ViewMode::Live);
        assert!(
            o.notice()
                .is_some_and(|n| n.contains("“mode” has the value “fast”")),
            "{:?}",
            o.notice()
        );
    }

    /// Contract: `listen=x|z` turns Listen on with that quantity and `slowing=S` sets its
    /// slowing, in either order; both are written back; a slowing without a listen, out of
    /// range or not a number, and a listen of another quantity, are refused by name.
    #[test]
    fn listen_and_its_slowing_are_link_keys() {
        let base = Link::default();
        let l = Link::parse("order=2&slowing=4&listen=z", &base).expect("a good link");
        assert_eq!(l.listen, Some((Signal::Z, 4.0)));
        assert!(
            l.to_fragment().ends_with("&listen=z&slowing=4"),
            "{}",
            l.to_fragment()
        );
        assert_eq!(Link::parse(&l.to_fragment(), &base), Ok(l));
        let x = Link::parse("listen=x", &base).expect("a good link");
        assert_eq!(x.listen, Some((Signal::X, 1.0)));
        assert!(
            x.to_fragment().ends_with("&listen=x"),
            "{}",
            x.to_fragment()
        );
        assert_eq!(Link::parse("listen=off", &l).map(|l| l.listen), Ok(None));
        for (bad, named) in [
            ("slowing=4", "slowing"),
            ("listen=x&slowing=0.5", "slowing"),
            ("listen=x&slowing=1e4", "slowing"),
            ("listen=x&slowing=fast", "slowing"),
            ("listen=v", "listen"),
        ] {
            let o = Link::open(bad, &base);
            assert!(
                o.notice()
                    .is_some_and(|n| n.contains(&format!("“{named}”"))),
                "{bad}: {:?}",
                o.notice()
            );
        }
    }
}
