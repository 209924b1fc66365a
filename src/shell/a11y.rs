//! The browser's bridge from egui's AccessKit tree to assistive technology.
//!
//! egui draws every control into one canvas, so the page alone shows a
//! screen reader nothing. eframe 0.37 does not connect AccessKit on the web,
//! so this egui plugin does: it turns AccessKit on, and after each pass
//! mirrors the tree egui built into a visually hidden `<div>` beside the
//! canvas — one element per node with its ARIA role, name, value and state,
//! updated node by node (only what changed is written). Activating a mirrored
//! control (a screen reader's click) becomes an AccessKit action request in
//! the next pass, as a click on the canvas would. Keyboard users work in the
//! canvas itself (egui's Tab focus); the mirror's elements are not in the
//! page's tab order.

use egui::accesskit::{self, NodeId, Role, Toggled};
use std::cell::RefCell;
use std::collections::{HashMap, HashSet};
use wasm_bindgen::JsCast as _;
use wasm_bindgen::closure::Closure;

/// The mirror's container: in the accessibility tree, not on screen.
const HIDDEN_STYLE: &str = "position:absolute;left:0;top:0;width:1px;height:1px;overflow:hidden;\
    clip-path:inset(50%);white-space:nowrap;pointer-events:none";

/// The first frame whose tree is mirrored.
const FIRST_MIRRORED_FRAME: u64 = 3;

/// The name given to eframe's own hidden text input (where typing into a
/// focused field goes), which would otherwise be an unnamed textbox.
const TEXT_AGENT_NAME: &str = "typing into the focused field";

/// Names eframe's text input if it is in the page yet; returns whether it is.
fn name_text_agent(document: &web_sys::Document) -> bool {
    let Ok(Some(input)) = document.query_selector("body > input:not([aria-label])") else {
        return document
            .query_selector("body > input[aria-label]")
            .is_ok_and(|e| e.is_some());
    };
    input.set_attribute("aria-label", TEXT_AGENT_NAME).is_ok()
}

/// One node's element and what was last written into it.
struct Mirrored {
    element: web_sys::Element,
    written: String,
    children: Vec<NodeId>,
    /// Keeps the click listener alive while the element is.
    _on_click: Option<Closure<dyn FnMut()>>,
}

/// The container and its elements by node.
struct Mirror {
    container: web_sys::Element,
    nodes: HashMap<NodeId, Mirrored>,
    root: Option<NodeId>,
    /// Whether eframe's text input has its name.
    text_agent_named: bool,
    /// Frames drawn so far.
    frames: u64,
}

thread_local! {
    static MIRROR: RefCell<Option<Mirror>> = const { RefCell::new(None) };
    static REQUESTS: RefCell<Vec<accesskit::ActionRequest>> = const { RefCell::new(Vec::new()) };
}

/// The egui plugin (its state lives in the page's thread, see `MIRROR`).
pub struct DomMirror;

impl egui::Plugin for DomMirror {
    fn debug_name(&self) -> &'static str {
        "accesskit_dom_mirror"
    }

    fn setup(&mut self, _ctx: &egui::Context) {
        let Some(document) = web_sys::window().and_then(|w| w.document()) else {
            return;
        };
        let (Ok(container), Some(body)) = (document.create_element("div"), document.body()) else {
            return;
        };
        let _ = container.set_attribute("id", "clpt_a11y");
        let _ = container.set_attribute("style", HIDDEN_STYLE);
        let _ = container.set_attribute("aria-label", "CLPT Lab controls");
        let _ = body.append_child(&container);
        MIRROR.with(|m| {
            *m.borrow_mut() = Some(Mirror {
                container,
                nodes: HashMap::new(),
                root: None,
                text_agent_named: name_text_agent(&document),
                frames: 0,
            })
        });
    }

    fn input_hook(&mut self, _ctx: &egui::Context, input: &mut egui::RawInput) {
        REQUESTS.with(|r| {
            input
                .events
                .extend(r.borrow_mut().drain(..).map(egui::Event::AccessKitActionRequest));
        });
    }

    fn output_hook(&mut self, ctx: &egui::Context, output: &mut egui::FullOutput) {
        // The first frames are drawn without the tree (it would delay the first
        // paint): AccessKit is turned on after them, and the mirror follows.
        let frame = MIRROR.with(|m| {
            m.borrow_mut().as_mut().map(|m| {
                m.frames += 1;
                m.frames
            })
        });
        if frame == Some(FIRST_MIRRORED_FRAME - 1) {
            ctx.enable_accesskit();
            ctx.request_repaint();
        }
        let Some(update) = output.platform_output.accesskit_update.take() else {
            return;
        };
        MIRROR.with(|m| {
            if let Some(mirror) = m.borrow_mut().as_mut() {
                mirror.apply(&update, ctx);
            }
        });
    }
}

/// The ARIA role of an AccessKit role (`None`: a plain container or text).
fn aria_role(role: Role) -> Option<&'static str> {
    Some(match role {
        Role::Button | Role::DefaultButton => "button",
        Role::CheckBox => "checkbox",
        Role::RadioButton => "radio",
        Role::Switch => "switch",
        Role::Slider => "slider",
        Role::SpinButton => "spinbutton",
        Role::TextInput | Role::MultilineTextInput | Role::SearchInput => "textbox",
        Role::ComboBox => "combobox",
        Role::Link => "link",
        Role::Image => "img",
        Role::ProgressIndicator => "progressbar",
        Role::Tab => "tab",
        Role::TabList => "tablist",
        Role::Window => "region",
        Role::Heading => "heading",
        _ => return None,
    })
}

impl Mirror {
    /// Writes a tree update into the elements: new nodes created, changed
    /// ones rewritten, children reordered where their list changed, and the
    /// nodes no longer in the tree removed.
    fn apply(&mut self, update: &accesskit::TreeUpdate, ctx: &egui::Context) {
        let Some(document) = web_sys::window().and_then(|w| w.document()) else {
            return;
        };
        if !self.text_agent_named {
            self.text_agent_named = name_text_agent(&document);
        }
        let by_id: HashMap<NodeId, &accesskit::Node> = update.nodes.iter().map(|(id, n)| (*id, n)).collect();
        // The name of a node: its label, else the text of the nodes that label it.
        let name_of = |node: &accesskit::Node| -> Option<String> {
            node.label().map(str::to_string).or_else(|| {
                let parts: Vec<String> = node
                    .labelled_by()
                    .iter()
                    .filter_map(|l| by_id.get(l))
                    .filter_map(|l| l.label().or(l.value()).map(str::to_string))
                    .collect();
                (!parts.is_empty()).then(|| parts.join(" "))
            })
        };
        let mut present = HashSet::with_capacity(update.nodes.len());
        // Children are put in order only when an element was made or a child list changed.
        let mut reorder = false;
        for (id, node) in &update.nodes {
            present.insert(*id);
            let role = aria_role(node.role());
            let name = name_of(node);
            let value = node.value().map(str::to_string);
            let written = format!(
                "{role:?}|{name:?}|{value:?}|{:?}|{:?}|{:?}|{:?}|{}",
                node.numeric_value(),
                node.min_numeric_value(),
                node.max_numeric_value(),
                node.toggled(),
                node.is_disabled()
            );
            let entry = match self.nodes.entry(*id) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(e) => {
                    let Ok(element) = document.create_element("div") else {
                        continue;
                    };
                    let on_click = role.is_some().then(|| {
                        let (ctx, target) = (ctx.clone(), *id);
                        let click = Closure::<dyn FnMut()>::new(move || {
                            REQUESTS.with(|r| {
                                r.borrow_mut().push(accesskit::ActionRequest {
                                    action: accesskit::Action::Click,
                                    target_tree: accesskit::TreeId::ROOT,
                                    target_node: target,
                                    data: None,
                                })
                            });
                            ctx.request_repaint();
                        });
                        let _ = element.add_event_listener_with_callback("click", click.as_ref().unchecked_ref());
                        click
                    });
                    reorder = true;
                    e.insert(Mirrored {
                        element,
                        written: String::new(),
                        children: Vec::new(),
                        _on_click: on_click,
                    })
                }
            };
            if entry.written != written {
                write_node(&entry.element, node, role, name.as_deref(), value.as_deref());
                entry.written = written;
            }
            if entry.children != node.children() {
                entry.children = node.children().to_vec();
                reorder = true;
            }
        }
        self.nodes.retain(|id, m| {
            let keep = present.contains(id);
            if !keep {
                m.element.remove();
            }
            keep
        });
        // Children in their order (appending moves an element to the end).
        for (id, _) in update.nodes.iter().filter(|_| reorder) {
            let Some(parent) = self.nodes.get(id) else { continue };
            let in_order = parent.children.iter().all(|c| self.nodes.contains_key(c)) && {
                let dom = parent.element.children();
                dom.length() as usize == parent.children.len()
                    && parent.children.iter().enumerate().all(|(i, c)| {
                        dom.item(i as u32)
                            .is_some_and(|e| self.nodes.get(c).is_some_and(|m| m.element == e))
                    })
            };
            if !in_order {
                for c in &parent.children {
                    if let Some(child) = self.nodes.get(c) {
                        let _ = parent.element.append_child(&child.element);
                    }
                }
            }
        }
        let root = update.tree.as_ref().map(|t| t.root).or(self.root);
        if root != self.root || self.container.child_element_count() == 0 {
            if let Some(r) = root.and_then(|r| self.nodes.get(&r)) {
                let _ = self.container.append_child(&r.element);
            }
            self.root = root;
        }
    }
}

/// Writes one node's role, name, value and state as ARIA attributes.
fn write_node(
    e: &web_sys::Element,
    node: &accesskit::Node,
    role: Option<&str>,
    name: Option<&str>,
    value: Option<&str>,
) {
    let set = |k: &str, v: Option<String>| {
        let _ = match v {
            Some(v) => e.set_attribute(k, &v),
            None => e.remove_attribute(k),
        };
    };
    set("role", role.map(str::to_string));
    set("aria-label", name.map(str::to_string));
    set("aria-valuenow", node.numeric_value().map(|v| v.to_string()));
    set("aria-valuemin", node.min_numeric_value().map(|v| v.to_string()));
    set("aria-valuemax", node.max_numeric_value().map(|v| v.to_string()));
    // A value that is text (a field's contents, a slider's shown number) is its value text.
    let value_text = match (role, value) {
        (Some("slider" | "spinbutton" | "progressbar"), Some(v)) => Some(v.to_string()),
        _ => None,
    };
    set("aria-valuetext", value_text);
    // A toggled button (a selectable label) is pressed or not; a checkbox is checked.
    let toggled = node.toggled().map(|t| match t {
        Toggled::True => "true".to_string(),
        Toggled::False => "false".to_string(),
        Toggled::Mixed => "mixed".to_string(),
    });
    let pressed = role == Some("button");
    set("aria-pressed", toggled.clone().filter(|_| pressed));
    set("aria-checked", toggled.filter(|_| !pressed));
    set("aria-disabled", node.is_disabled().then(|| "true".to_string()));
    set("tabindex", role.map(|_| "-1".to_string()));
    // Text: a label's words, or a field's contents (the value of a textbox is its text).
    // A label's text runs repeat its value: they are left silent.
    let own_text = match role {
        None if node.role() == Role::TextRun => "",
        None | Some("textbox") => value.unwrap_or(""),
        _ => "",
    };
    // The element's text is its own text node (its first child when it has one).
    let first_text = e.first_child().filter(|c| c.node_type() == web_sys::Node::TEXT_NODE);
    match (first_text, own_text.is_empty()) {
        (Some(t), _) => t.set_text_content(Some(own_text)),
        (None, false) => {
            if let Some(doc) = e.owner_document() {
                let t = doc.create_text_node(own_text);
                let _ = e.insert_before(&t, e.first_child().as_ref());
            }
        }
        (None, true) => {}
    }
}
