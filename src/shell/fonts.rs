//! The app's fonts: egui's own Ubuntu-Light (text), Hack (formulas in
//! monospace) and egui-icons. The desktop has them built in (eframe's
//! `default_fonts`). The browser starts with Ubuntu-Light cut down to the
//! characters the app's text and egui's widgets use (`assets/first_font/`,
//! made by `scripts/make_fonts.py`: 53 kB gzip instead of the full fonts'
//! 320 kB), a file beside the page that the page preloads while the wasm
//! downloads and the start awaits ([`fetch_first_font`]); never inside the
//! wasm. It then fetches the full fonts; they replace the first one when they
//! arrive, so text typed or opened later that needs more glyphs has them.

use egui::{FontData, FontDefinitions, FontFamily, FontTweak};
use std::sync::Arc;

/// Where the browser fetches its first font (the page's `first_font/`, from
/// `assets/first_font/`; `web/index.html` preloads it).
pub const FIRST_FONT: &str = "first_font/Ubuntu-Light.ttf";
/// egui's special icons (the git, GitHub and OS logos), 3.5 kB.
pub const EGUI_ICONS: &[u8] = include_bytes!("../../assets/fonts/egui-icons.ttf");
/// Where the browser fetches the full fonts (the page's `fonts/`, from `assets/fonts/`).
pub const FULL_FONTS: [&str; 2] = ["fonts/Ubuntu-Light.ttf", "fonts/Hack-Regular.ttf"];

/// egui's font families over the given Ubuntu-Light and, when given, Hack:
/// as egui's defaults, Monospace is Hack with Ubuntu-Light for what Hack lacks
/// (Ubuntu-Light alone until Hack is there), and egui-icons last.
pub fn definitions(ubuntu: FontData, hack: Option<FontData>) -> FontDefinitions {
    let mut defs = FontDefinitions::empty();
    defs.font_data.insert("Ubuntu-Light".into(), Arc::new(ubuntu));
    defs.font_data.insert(
        "egui-icons".into(),
        Arc::new(FontData::from_static(EGUI_ICONS).tweak(FontTweak {
            scale: 0.90,
            ..Default::default()
        })),
    );
    let mut mono = Vec::new();
    if let Some(hack) = hack {
        defs.font_data.insert("Hack".into(), Arc::new(hack));
        mono.push("Hack".to_string());
    }
    mono.extend(["Ubuntu-Light".to_string(), "egui-icons".to_string()]);
    defs.families.insert(FontFamily::Monospace, mono);
    defs.families.insert(
        FontFamily::Proportional,
        vec!["Ubuntu-Light".to_string(), "egui-icons".to_string()],
    );
    defs
}

/// The browser's first fonts: the Ubuntu-Light subset (its bytes) and egui-icons.
pub fn first_frame(ubuntu_subset: FontData) -> FontDefinitions {
    definitions(ubuntu_subset, None)
}

#[cfg(target_arch = "wasm32")]
thread_local! {
    static FIRST: std::cell::RefCell<Option<Vec<u8>>> = const { std::cell::RefCell::new(None) };
}

/// Fetches the first font (web; the page preloaded it), for [`install`]: the
/// start awaits it before the app starts. The error names the file.
#[cfg(target_arch = "wasm32")]
pub async fn fetch_first_font() -> Result<(), String> {
    let bytes = crate::shell::platform::fetch_bytes(FIRST_FONT).await?;
    FIRST.with(|f| *f.borrow_mut() = Some(bytes));
    Ok(())
}

/// Installs the first fonts and starts fetching the full ones (web); on the
/// desktop egui's built-in fonts are already there.
pub fn install(ctx: &egui::Context) {
    #[cfg(target_arch = "wasm32")]
    {
        match FIRST.with(|f| f.borrow_mut().take()) {
            Some(first) => ctx.set_fonts(first_frame(FontData::from_owned(first))),
            None => log::error!("CLPT Lab: {FIRST_FONT} was not fetched before the start"),
        }
        let ctx = ctx.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let ubuntu = crate::shell::platform::fetch_bytes(FULL_FONTS[0]).await;
            let hack = crate::shell::platform::fetch_bytes(FULL_FONTS[1]).await;
            match (ubuntu, hack) {
                (Ok(u), Ok(h)) => {
                    ctx.set_fonts(definitions(FontData::from_owned(u), Some(FontData::from_owned(h))));
                    ctx.request_repaint();
                }
                // The first fonts stay: the app's own text is covered by them.
                (Err(e), _) | (_, Err(e)) => log::warn!("full fonts not loaded: {e}"),
            }
        });
    }
    #[cfg(not(target_arch = "wasm32"))]
    let _ = ctx;
}

#[cfg(test)]
mod tests {
    use super::*;
    use skrifa::MetadataProvider as _;

    const ROOT: &str = env!("CARGO_MANIFEST_DIR");
    const UBUNTU_SUBSET: &[u8] = include_bytes!("../../assets/first_font/Ubuntu-Light.ttf");

    fn has(font: &[u8], c: char) -> bool {
        skrifa::FontRef::new(font).is_ok_and(|f| f.charmap().map(c).is_some())
    }

    /// Every character of the app's sources and assets that the full
    /// Ubuntu-Light has, and all of Basic Latin and Latin-1.
    fn needed(full: &[u8]) -> Vec<char> {
        let mut files = Vec::new();
        let mut dirs = vec![
            std::path::PathBuf::from(ROOT).join("src"),
            std::path::PathBuf::from(ROOT).join("crates"),
            std::path::PathBuf::from(ROOT).join("assets"),
        ];
        while let Some(d) = dirs.pop() {
            for e in std::fs::read_dir(&d).unwrap().flatten() {
                let p = e.path();
                if p.is_dir() && !p.ends_with("tests") {
                    dirs.push(p);
                } else if p.extension().is_some_and(|x| x == "rs" || x == "json") {
                    files.push(p);
                }
            }
        }
        let mut chars: std::collections::BTreeSet<char> = (' '..='~').chain('\u{a0}'..='\u{ff}').collect();
        for f in files {
            chars.extend(
                std::fs::read_to_string(&f)
                    .unwrap_or_default()
                    .chars()
                    .filter(|c| *c > '~'),
            );
        }
        chars.into_iter().filter(|&c| has(full, c)).collect()
    }

    #[test]
    fn the_first_font_has_every_character_the_app_writes() {
        let full = std::fs::read(format!("{ROOT}/assets/fonts/Ubuntu-Light.ttf")).unwrap();
        let needed = needed(&full);
        // More than the 191 of Basic Latin and Latin-1: the sources add their own.
        assert!(
            needed.len() > 191 && needed.contains(&'β') && needed.contains(&'≤'),
            "{}",
            needed.len()
        );
        let missing: String = needed.iter().filter(|&&c| !has(UBUNTU_SUBSET, c)).collect();
        assert!(
            missing.is_empty(),
            "the first-frame font lacks {missing:?}: run scripts/make_fonts.py and commit assets/first_font/"
        );
        assert!(
            !has(UBUNTU_SUBSET, '\u{416}'),
            "a subset (Cyrillic is left to the full font)"
        );
        assert!(has(&full, '\u{416}'));
        assert!(
            UBUNTU_SUBSET.len() * 3 < full.len(),
            "{} of {} bytes",
            UBUNTU_SUBSET.len(),
            full.len()
        );
    }

    #[test]
    fn the_full_fonts_make_egui_s_own_definitions() {
        let read = |n: &str| std::fs::read(format!("{ROOT}/assets/fonts/{n}")).unwrap();
        let ours = definitions(
            FontData::from_owned(read("Ubuntu-Light.ttf")),
            Some(FontData::from_owned(read("Hack-Regular.ttf"))),
        );
        // The desktop build has egui's default fonts: the browser's full set is the same.
        let egui = FontDefinitions::default();
        assert_eq!(ours.families, egui.families);
        assert_eq!(
            ours.font_data.keys().collect::<Vec<_>>(),
            egui.font_data.keys().collect::<Vec<_>>()
        );
        for (name, data) in &egui.font_data {
            let mine = &ours.font_data[name];
            let (a, b): (&[u8], &[u8]) = ((*mine.font).as_ref(), (*data.font).as_ref());
            assert!(a == b, "{name}: the same bytes ({} and {})", a.len(), b.len());
            assert_eq!(mine.tweak, data.tweak, "{name}");
        }
        let first = first_frame(FontData::from_static(UBUNTU_SUBSET));
        assert_eq!(
            first.families[&FontFamily::Proportional],
            egui.families[&FontFamily::Proportional]
        );
        assert_eq!(first.families[&FontFamily::Monospace], ["Ubuntu-Light", "egui-icons"]);
    }
}
