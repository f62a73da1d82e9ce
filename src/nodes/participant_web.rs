//! The participant page's server (issue 10): the page, its script and style (compiled into the
//! binary: nothing comes from the internet), and one WebSocket per open page. A driver only
//! moves messages: every page gets the layout and then the latest view each time it changes;
//! what a page sends is parsed here into a [`PageCommand`] (or counted as rejected) and handed
//! to the driver, which alone decides what it means.

use crate::error::NodeError;
use crate::maze::Move;
use crate::protocol::{StepKey, TrialKey};
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::http::header;
use axum::response::IntoResponse;
use axum::routing::get;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;
use tokio::sync::watch;

const INDEX: &str = include_str!("../../web/participant/index.html");
const SCRIPT: &str = include_str!("../../web/participant/app.js");
const STYLE: &str = include_str!("../../web/participant/style.css");

/// Longest message a page may send (a move is under 200 bytes).
const MAX_PAGE_MESSAGE: usize = 4096;

/// What a page asked for, parsed.
#[derive(Debug, Clone, PartialEq)]
pub enum PageCommand {
    /// The instructions were read.
    Start,
    /// Begin the trials that follow the practice introduction.
    Begin,
    /// A move for a step, as the page saw it.
    Move {
        /// The step it answers.
        key: StepKey,
        /// Whether the page showed a practice trial.
        practice: bool,
        /// The move.
        r#move: Move,
        /// When the server received it.
        received: Instant,
        /// Milliseconds from the state drawn to the key press, as the page measured them.
        page_ms: Option<f64>,
    },
}

#[derive(serde::Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
enum PageMessage {
    Start,
    Begin,
    Move { run: u32, trial: u32, step: u32, practice: bool, r#move: String, shown_ms: Option<f64> },
}

/// Parses one page message; the error says what was wrong with it.
pub fn parse_command(text: &str, received: Instant) -> Result<PageCommand, String> {
    if text.len() > MAX_PAGE_MESSAGE {
        return Err(format!("a page message of {} bytes (at most {MAX_PAGE_MESSAGE})", text.len()));
    }
    let message: PageMessage = serde_json::from_str(text).map_err(|e| format!("page message: {e}"))?;
    Ok(match message {
        PageMessage::Start => PageCommand::Start,
        PageMessage::Begin => PageCommand::Begin,
        PageMessage::Move { run, trial, step, practice, r#move, shown_ms } => {
            let r#move =
                Move::from_name(&r#move).ok_or_else(|| format!("page message: move = {move:?} is not a move"))?;
            let page_ms = shown_ms.filter(|ms| ms.is_finite() && *ms >= 0.0);
            PageCommand::Move {
                key: StepKey { trial: TrialKey::new(run, trial), step },
                practice,
                r#move,
                received,
                page_ms,
            }
        }
    })
}

/// The running server: its address, the pages' commands and the view every page shows.
pub struct PageServer {
    /// Where it listens (the port is the actual one when 0 was asked for).
    pub addr: SocketAddr,
    /// Commands from every page, in arrival order.
    pub commands: smol::channel::Receiver<PageCommand>,
    views: watch::Sender<String>,
    /// Page messages that could not be parsed.
    pub rejected: Arc<AtomicUsize>,
}

impl PageServer {
    /// Shows `view` (JSON) on every open page, and on every page opened later.
    pub fn show(&self, view: String) {
        self.views.send_replace(view);
    }
}

#[derive(Clone)]
struct Shared {
    layout: Arc<String>,
    views: watch::Receiver<String>,
    commands: smol::channel::Sender<PageCommand>,
    rejected: Arc<AtomicUsize>,
}

/// Binds `addr` and serves the page from a thread of its own; `layout` (JSON) is sent to every
/// page first.
pub fn serve(addr: SocketAddr, layout: String) -> Result<PageServer, NodeError> {
    let listener = std::net::TcpListener::bind(addr)
        .map_err(|e| NodeError::Setup(format!("http_address/http_port {addr}: {e}")))?;
    let addr = listener.local_addr().map_err(|e| NodeError::Io(e.to_string()))?;
    listener.set_nonblocking(true).map_err(|e| NodeError::Io(e.to_string()))?;
    let (commands_tx, commands) = smol::channel::bounded(1024);
    let (views, views_rx) = watch::channel(String::new());
    let rejected = Arc::new(AtomicUsize::new(0));
    let shared =
        Shared { layout: Arc::new(layout), views: views_rx, commands: commands_tx, rejected: rejected.clone() };
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .enable_time()
        .build()
        .map_err(|e| NodeError::Setup(format!("page server runtime: {e}")))?;
    std::thread::Builder::new()
        .name("participant-page".into())
        .spawn(move || {
            runtime.block_on(async move {
                let app = axum::Router::new()
                    .route("/", get(|| async { ([(header::CONTENT_TYPE, "text/html; charset=utf-8")], INDEX) }))
                    .route("/app.js", get(|| async { ([(header::CONTENT_TYPE, "text/javascript")], SCRIPT) }))
                    .route("/style.css", get(|| async { ([(header::CONTENT_TYPE, "text/css")], STYLE) }))
                    .route("/ws", get(upgrade))
                    .with_state(shared);
                match tokio::net::TcpListener::from_std(listener) {
                    Ok(listener) => {
                        if let Err(e) = axum::serve(listener, app).await {
                            log::error!("participant page server stopped: {e}");
                        }
                    }
                    Err(e) => log::error!("participant page server: {e}"),
                }
            })
        })
        .map_err(|e| NodeError::Setup(format!("page server thread: {e}")))?;
    Ok(PageServer { addr, commands, views, rejected })
}

async fn upgrade(ws: WebSocketUpgrade, State(shared): State<Shared>) -> impl IntoResponse {
    ws.max_message_size(MAX_PAGE_MESSAGE).on_upgrade(move |socket| page(socket, shared))
}

/// One open page: the layout, the current view and every later one out; commands in.
async fn page(mut socket: WebSocket, mut shared: Shared) {
    let layout = shared.layout.as_str().to_string();
    if socket.send(Message::Text(layout.into())).await.is_err() {
        return;
    }
    let current = shared.views.borrow_and_update().clone();
    if !current.is_empty() && socket.send(Message::Text(current.into())).await.is_err() {
        return;
    }
    loop {
        tokio::select! {
            changed = shared.views.changed() => {
                if changed.is_err() {
                    return;
                }
                let view = shared.views.borrow_and_update().clone();
                if socket.send(Message::Text(view.into())).await.is_err() {
                    return;
                }
            }
            received = socket.recv() => {
                let text = match received {
                    Some(Ok(Message::Text(text))) => text,
                    Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return,
                    Some(Ok(_)) => continue,
                };
                match parse_command(text.as_str(), Instant::now()) {
                    Ok(command) => {
                        if shared.commands.send(command).await.is_err() {
                            return;
                        }
                    }
                    Err(why) => {
                        let n = shared.rejected.fetch_add(1, Ordering::Relaxed) + 1;
                        super::log_rejection(n, &why);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn page_messages_are_parsed_or_rejected_with_what_was_wrong() {
        let now = Instant::now();
        let m = parse_command(
            r#"{"type":"move","run":1,"trial":2,"step":3,"practice":false,"move":"up","shown_ms":812.5}"#,
            now,
        );
        let key = StepKey { trial: TrialKey::new(1, 2), step: 3 };
        assert_eq!(
            m,
            Ok(PageCommand::Move { key, practice: false, r#move: Move::Up, received: now, page_ms: Some(812.5) })
        );
        assert_eq!(parse_command(r#"{"type":"start"}"#, now), Ok(PageCommand::Start));
        let bad = parse_command(r#"{"type":"move","run":1,"trial":2,"step":3,"practice":false,"move":"jump"}"#, now);
        assert!(bad.unwrap_err().contains("\"jump\" is not a move"));
        assert!(parse_command(r#"{"type":"teleport"}"#, now).is_err());
        assert!(parse_command(&"x".repeat(5000), now).unwrap_err().contains("at most 4096"));
    }
}
