//! The preview's HTTP server: the embedded page and its two assets, an
//! event stream of the status (Server-Sent Events, at most one event per
//! [`FRAME_INTERVAL`]; `/status` gives it once), the newest frame as PNG, pixel values and the
//! controls (for our page only). Nothing else is served: no file system access, unknown paths
//! are 404, and every request passes [`check_request`] first:
//!
//! - exactly one `Host` header, agreeing with an absolute request target
//!   (RFC 9110 7.2, RFC 9112 3.2: otherwise 400); on a loopback address it
//!   must name the server (403: a page on another site that rebinds its
//!   name to 127.0.0.1 cannot read the frames);
//! - an `Origin` header, when sent, must be the page's own origin (403: a
//!   page of another site cannot open streams or send controls);
//! - a body of at most [`MAX_BODY`] bytes on every route (413), read
//!   within [`BODY_TIMEOUT`] (408); the request head must arrive within
//!   [`HEADER_TIMEOUT`] and at most [`MAX_CONNECTIONS`] connections are
//!   served at once, so slow or idle clients cannot hold the server.
//!
//! The [`MAX_STREAMS`] event streams are never all held by others: a new
//! stream takes the oldest one's slot.

use super::FRAME_INTERVAL;
use super::state::{Pass, Shared, lock};
use axum::Router;
use axum::body::Bytes;
use axum::extract::Request;
use axum::extract::{DefaultBodyLimit, Path, Query, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use std::convert::Infallible;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

/// Largest request body accepted (the controls need none).
const MAX_BODY: usize = 1024;

/// Most event streams open at once.
const MAX_STREAMS: usize = 16;

/// Longest wait for a request's head once a connection is open or idle.
const HEADER_TIMEOUT: Duration = Duration::from_secs(5);

/// Longest wait for a request's body.
const BODY_TIMEOUT: Duration = Duration::from_secs(5);

/// Most connections served at once; more are closed at once.
const MAX_CONNECTIONS: usize = 64;

/// How often an event stream with nothing to send checks whether a newer
/// stream took its slot.
const EVICTION_CHECK: Duration = Duration::from_secs(1);

/// The header a control request must carry.
const CONTROL_HEADER: &str = "x-radiant-control";

/// Largest exposure accepted, in stops either way.
const MAX_EXPOSURE: f64 = 40.0;

const INDEX: &str = include_str!("page/index.html");
const SCRIPT: &str = include_str!("page/app.js");
const STYLE: &str = include_str!("page/style.css");

type SharedState = State<Arc<Shared>>;

/// Serves `shared` on `listener` from a new thread with its own
/// current-thread runtime.
pub fn spawn(listener: std::net::TcpListener, shared: Arc<Shared>) -> std::io::Result<()> {
    let hosts = Arc::new(allowed_hosts(listener.local_addr()?));
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build()?;
    std::thread::Builder::new().name("preview-http".into()).spawn(move || {
        runtime.block_on(async move {
            match tokio::net::TcpListener::from_std(listener) {
                Ok(listener) => serve(listener, router(shared, hosts)).await,
                Err(e) => eprintln!("radiant: warning: the preview server could not start: {e}"),
            }
        })
    })?;
    Ok(())
}

/// Accepts connections and serves each (HTTP/1.1, [`HEADER_TIMEOUT`] for
/// every request head) on its own task, at most [`MAX_CONNECTIONS`] at once.
async fn serve(listener: tokio::net::TcpListener, router: Router) {
    let slots = Arc::new(tokio::sync::Semaphore::new(MAX_CONNECTIONS));
    loop {
        let stream = match listener.accept().await {
            Ok((stream, _)) => stream,
            Err(_) => {
                // Out of file descriptors, say: wait, then go on.
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let Ok(slot) = slots.clone().try_acquire_owned() else { continue };
        let service = hyper_util::service::TowerToHyperService::new(router.clone());
        tokio::spawn(async move {
            let _slot = slot;
            let connection = hyper::server::conn::http1::Builder::new()
                .timer(hyper_util::rt::TokioTimer::new())
                .header_read_timeout(HEADER_TIMEOUT)
                .serve_connection(hyper_util::rt::TokioIo::new(stream), service);
            // A client that goes away is no error of the server's.
            let _ = connection.await;
        });
    }
}

/// The `Host` values a request may carry: on a loopback address, the
/// loopback names with the bound port; `None` (any host) on a public
/// address, which the user asked for with `--serve-public`.
fn allowed_hosts(addr: SocketAddr) -> Option<Vec<String>> {
    let port = addr.port();
    addr.ip()
        .is_loopback()
        .then(|| vec![format!("127.0.0.1:{port}"), format!("localhost:{port}"), format!("[::1]:{port}")])
}

/// The one `Host` of a request, if it has exactly one, readable, that
/// agrees with an absolute request target.
fn single_host(request: &Request) -> Option<String> {
    let mut hosts = request.headers().get_all(header::HOST).iter();
    let host = hosts.next()?.to_str().ok()?.to_string();
    let target_agrees = request.uri().authority().is_none_or(|a| a.as_str().eq_ignore_ascii_case(&host));
    (hosts.next().is_none() && target_agrees).then_some(host)
}

/// Refuses a request with no, several or conflicting `Host` headers (400),
/// one naming another host than ours on loopback (403, DNS rebinding), one
/// from a page of another origin (403), or one with a body over
/// [`MAX_BODY`] bytes (413) or that does not arrive in [`BODY_TIMEOUT`]
/// (408); the body is read here for every route.
async fn check_request(
    State(hosts): State<Arc<Option<Vec<String>>>>,
    request: Request,
    next: Next,
) -> Response {
    let refuse = |status: StatusCode, why: &'static str| (status, why).into_response();
    let Some(host) = single_host(&request) else {
        return refuse(StatusCode::BAD_REQUEST, "give exactly one Host header\n");
    };
    if let Some(allowed) = hosts.as_ref()
        && !allowed.iter().any(|a| a.eq_ignore_ascii_case(&host))
    {
        return refuse(StatusCode::FORBIDDEN, "unknown host\n");
    }
    let own_origin = format!("http://{host}");
    if request
        .headers()
        .get_all(header::ORIGIN)
        .iter()
        .any(|o| !o.as_bytes().eq_ignore_ascii_case(own_origin.as_bytes()))
    {
        return refuse(StatusCode::FORBIDDEN, "requests from other origins are refused\n");
    }
    let declared =
        request.headers().get(header::CONTENT_LENGTH).and_then(|v| v.to_str().ok()?.parse::<u64>().ok());
    if declared.is_some_and(|n| n > MAX_BODY as u64) {
        return refuse(StatusCode::PAYLOAD_TOO_LARGE, "request body too large\n");
    }
    let (parts, body) = request.into_parts();
    match tokio::time::timeout(BODY_TIMEOUT, axum::body::to_bytes(body, MAX_BODY)).await {
        Ok(Ok(bytes)) => next.run(Request::from_parts(parts, axum::body::Body::from(bytes))).await,
        Ok(Err(_)) => refuse(StatusCode::PAYLOAD_TOO_LARGE, "request body too large\n"),
        Err(_) => refuse(StatusCode::REQUEST_TIMEOUT, "the request body did not arrive in time\n"),
    }
}

fn router(shared: Arc<Shared>, hosts: Arc<Option<Vec<String>>>) -> Router {
    Router::new()
        .route("/", get(|| async { asset("text/html; charset=utf-8", INDEX) }))
        .route("/app.js", get(|| async { asset("text/javascript; charset=utf-8", SCRIPT) }))
        .route("/style.css", get(|| async { asset("text/css; charset=utf-8", STYLE) }))
        .route("/events", get(events))
        .route("/status", get(status))
        .route("/frame/{file}", get(frame))
        .route("/pixel", get(pixel))
        .route("/control/{action}", post(control))
        .fallback(|| async { not_found() })
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .layer(middleware::from_fn_with_state(hosts, check_request))
        .with_state(shared)
}

fn asset(content_type: &'static str, body: &'static str) -> Response {
    let policy = "default-src 'self'; img-src 'self' blob:; style-src 'self'; script-src 'self'";
    (
        [(header::CONTENT_TYPE, content_type), (header::CACHE_CONTROL, "no-store")],
        [(header::CONTENT_SECURITY_POLICY, policy)],
        body,
    )
        .into_response()
}

fn not_found() -> Response {
    (StatusCode::NOT_FOUND, "not found\n").into_response()
}

fn json(text: String) -> Response {
    ([(header::CONTENT_TYPE, "application/json"), (header::CACHE_CONTROL, "no-store")], text).into_response()
}

/// The status as an event stream: one event at once, then one per
/// change, at most one per `FRAME_INTERVAL`, ending after "done" or when
/// a newer stream takes its slot.
async fn events(State(shared): SharedState) -> Response {
    let guard = shared.join(MAX_STREAMS);
    let rx = shared.version.subscribe();
    // State: the change receiver, the slot guard, and whether the next
    // event is the first (sent at once) or comes after "done" (none).
    let start = (rx, shared, guard, Some(true));
    let stream = futures_util::stream::unfold(start, |(mut rx, shared, guard, first)| async move {
        if !first? {
            tokio::time::sleep(FRAME_INTERVAL).await;
            loop {
                if guard.evicted() {
                    return None;
                }
                match tokio::time::timeout(EVICTION_CHECK, rx.changed()).await {
                    Ok(changed) => break changed.ok()?,
                    Err(_) => continue,
                }
            }
        }
        rx.borrow_and_update();
        let (text, done) = {
            let status = lock(&shared.status);
            (serde_json::to_string(&*status).ok()?, status.pass == Pass::Done)
        };
        let event = Event::default().event("status").data(text);
        Some((Ok::<_, Infallible>(event), (rx, shared, guard, (!done).then_some(false))))
    });
    Sse::new(stream).keep_alive(KeepAlive::default()).into_response()
}

/// `/status`: the status the events carry, once.
async fn status(State(shared): SharedState) -> Response {
    match serde_json::to_string(&*lock(&shared.status)) {
        Ok(text) => json(text),
        Err(_) => StatusCode::INTERNAL_SERVER_ERROR.into_response(),
    }
}

#[derive(serde::Deserialize)]
struct FrameQuery {
    layer: Option<String>,
    /// Stops: the PNG shows radiance × 2^exposure.
    exposure: Option<f64>,
}

/// `/frame/N.png`: the newest frame (N only tells caches apart).
async fn frame(
    State(shared): SharedState,
    Path(file): Path<String>,
    Query(q): Query<FrameQuery>,
) -> Response {
    if file.strip_suffix(".png").and_then(|n| n.parse::<u64>().ok()).is_none() {
        return not_found();
    }
    let exposure = q.exposure.unwrap_or(0.0);
    if !(exposure.is_finite() && exposure.abs() <= MAX_EXPOSURE) {
        return (StatusCode::BAD_REQUEST, "exposure: give stops from -40 to 40\n").into_response();
    }
    let Some(frame) = shared.latest_frame() else { return not_found() };
    let layer = q.layer.unwrap_or_else(|| "final".into());
    match tokio::task::spawn_blocking(move || frame.png(&layer, exposure)).await {
        Ok(Some(png)) => {
            ([(header::CONTENT_TYPE, "image/png"), (header::CACHE_CONTROL, "no-store")], png).into_response()
        }
        _ => not_found(),
    }
}

#[derive(serde::Deserialize)]
struct PixelQuery {
    x: u32,
    y: u32,
}

/// `/pixel?x=&y=`: linear values of every layer of the newest frame.
async fn pixel(State(shared): SharedState, Query(q): Query<PixelQuery>) -> Response {
    let Some(frame) = shared.latest_frame() else { return not_found() };
    let Some(values) = frame.pixel(q.x, q.y) else {
        return (StatusCode::BAD_REQUEST, "pixel outside the image\n").into_response();
    };
    let layers: serde_json::Map<String, serde_json::Value> =
        values.into_iter().map(|(name, rgb)| (name, serde_json::json!(rgb))).collect();
    json(serde_json::json!({ "frame": frame.id, "x": q.x, "y": q.y, "layers": layers }).to_string())
}

/// `POST /control/{pause,resume,interrupt,stop}` with the header
/// [`CONTROL_HEADER`]: a page of another origin cannot send it without a
/// CORS preflight, which is never granted, so only our page controls the
/// run. The body is read (and so limited) but not used.
async fn control(
    State(shared): SharedState,
    Path(action): Path<String>,
    headers: HeaderMap,
    _body: Bytes,
) -> Response {
    if !headers.contains_key(CONTROL_HEADER) {
        return (StatusCode::FORBIDDEN, "controls need the x-radiant-control header\n").into_response();
    }
    match action.as_str() {
        "pause" => shared.control(|c| c.paused = true),
        "resume" => shared.control(|c| c.paused = false),
        "interrupt" => shared.control(|c| c.interrupt = true),
        "stop" => shared.control(|c| c.stop = true),
        _ => return not_found(),
    }
    StatusCode::NO_CONTENT.into_response()
}
