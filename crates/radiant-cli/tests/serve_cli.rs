//! `--serve` end to end: a real `radiant` process, talked to with a tiny
//! HTTP/1.1 client over std's TcpStream. Checks the page, the event
//! stream and its frames, the answers to bad requests (unknown paths,
//! large bodies, too many streams) while the render goes on, and that
//! "stop" and "interrupt" end the run with its outputs written and exit 0.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-serve-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Starts `radiant ARGS` and returns it with the address of its preview,
/// read from the URL it prints on stderr.
fn start(dir: &Path, args: &[&str]) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .current_dir(dir)
        .args(args)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let addr = loop {
        let line = lines.next().expect("radiant exited before printing the preview URL").unwrap();
        if let Some(rest) = line.split("preview at http://").nth(1) {
            break rest.trim_end_matches('/').to_string();
        }
    };
    // Keep draining stderr so the child never blocks on a full pipe.
    std::thread::spawn(move || lines.for_each(drop));
    (child, addr)
}

/// One request with `Connection: close`; (status, head, body).
fn request(addr: &str, method: &str, path: &str, body: &[u8]) -> (u16, String, Vec<u8>) {
    request_with(addr, method, path, "", body)
}

/// A control request as the page sends it (with its header); the status.
fn control(addr: &str, action: &str, body: &[u8]) -> u16 {
    request_with(addr, "POST", &format!("/control/{action}"), "x-radiant-control: 1\r\n", body).0
}

/// [`request`] with extra header lines (each ending in CRLF).
/// The status of `GET /` naming another host than the server's.
fn foreign_host(addr: &str) -> u16 {
    let mut stream = std::net::TcpStream::connect(addr).unwrap();
    write!(stream, "GET / HTTP/1.1\r\nHost: rebound.example:80\r\nConnection: close\r\n\r\n").unwrap();
    let mut reply = String::new();
    stream.read_to_string(&mut reply).unwrap();
    reply.split(' ').nth(1).and_then(|c| c.parse().ok()).unwrap_or(0)
}

fn request_with(addr: &str, method: &str, path: &str, headers: &str, body: &[u8]) -> (u16, String, Vec<u8>) {
    let mut stream = TcpStream::connect(addr).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\n{headers}Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).unwrap();
    // A server may answer (413) without reading a large body; the answer
    // is read even if the rest of the write or the read then fails.
    let _ = stream.write_all(body);
    let mut bytes = Vec::new();
    let mut buf = [0u8; 8192];
    while let Ok(n) = stream.read(&mut buf) {
        if n == 0 {
            break;
        }
        bytes.extend_from_slice(&buf[..n]);
    }
    let split = bytes.windows(4).position(|w| w == b"\r\n\r\n").expect("no HTTP head");
    let head = String::from_utf8_lossy(&bytes[..split]).into_owned();
    let status = head.split(' ').nth(1).and_then(|s| s.parse().ok()).expect("no status");
    (status, head, bytes[split + 4..].to_vec())
}

/// An open event stream.
struct Events {
    reader: BufReader<TcpStream>,
}

impl Events {
    /// Opens `/events`; `None` when the server refuses (status != 200).
    fn open(addr: &str) -> Result<Events, u16> {
        let mut stream = TcpStream::connect(addr).unwrap();
        stream.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        write!(stream, "GET /events HTTP/1.1\r\nHost: {addr}\r\nAccept: text/event-stream\r\n\r\n").unwrap();
        let mut reader = BufReader::new(stream);
        let mut status_line = String::new();
        reader.read_line(&mut status_line).unwrap();
        match status_line.split(' ').nth(1).and_then(|s| s.parse::<u16>().ok()) {
            Some(200) => Ok(Events { reader }),
            other => Err(other.unwrap_or(0)),
        }
    }

    /// The next status event's JSON (chunk-size lines are skipped).
    fn next(&mut self) -> serde_json::Value {
        loop {
            let mut line = String::new();
            assert!(self.reader.read_line(&mut line).unwrap() > 0, "event stream closed");
            if let Some(data) = line.strip_prefix("data: ") {
                return serde_json::from_str(data.trim_end()).unwrap();
            }
        }
    }

    /// Reads events until one shows a frame newer than `after`; its id.
    fn frame_after(&mut self, after: u64) -> u64 {
        loop {
            let frame = self.next()["frame"].as_u64().unwrap();
            if frame > after {
                return frame;
            }
        }
    }
}

/// Waits for the child to exit (at most 30 s) and returns its exit code.
fn wait(child: &mut Child) -> Option<i32> {
    let deadline = Instant::now() + Duration::from_secs(30);
    while Instant::now() < deadline {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code();
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    panic!("radiant did not exit after stop");
}

#[test]
fn render_preview_serves_frames_refuses_bad_requests_and_stops_on_request() {
    let dir = scratch("render");
    let args =
        ["render", "--serve", "127.0.0.1:0", "--width", "64", "--height", "64", "--time", "60", "-o", "out"];
    let (mut child, addr) = start(&dir, &args);

    let (status, head, page) = request(&addr, "GET", "/", b"");
    assert_eq!(status, 200);
    assert!(head.to_ascii_lowercase().contains("content-type: text/html"), "{head}");
    let page = String::from_utf8_lossy(&page);
    assert!(page.contains("<script src=\"/app.js\">") && page.contains("id=\"interrupt\""), "{page}");
    assert_eq!(request(&addr, "GET", "/app.js", b"").0, 200);

    // Two frames over the event stream, each fetched as a PNG.
    let mut events = Events::open(&addr).unwrap();
    let first = events.frame_after(0);
    let second = events.frame_after(first);
    for id in [first, second] {
        let (status, head, png) = request(&addr, "GET", &format!("/frame/{id}.png?exposure=1"), b"");
        assert_eq!(status, 200, "{head}");
        assert_eq!(&png[..4], b"\x89PNG");
    }
    let status = events.next();
    assert_eq!((status["pass"].as_str(), status["width"].as_u64()), (Some("camera"), Some(64)));
    assert!(status["spp"].as_f64().unwrap() > 0.0);
    let (status, _, body) = request(&addr, "GET", "/pixel?x=3&y=60", b"");
    assert_eq!(status, 200);
    let pixel: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(pixel["layers"]["final"].as_array().map(Vec::len), Some(3));

    // Bad requests: all 4xx, none of them stopping the render.
    assert_eq!(request(&addr, "GET", "/etc/passwd", b"").0, 404);
    assert_eq!(request(&addr, "GET", "/../Cargo.toml", b"").0, 404);
    assert_eq!(request(&addr, "GET", "/frame/x.png", b"").0, 404);
    assert_eq!(request(&addr, "GET", "/frame/1.png?layer=nope", b"").0, 404);
    assert_eq!(request(&addr, "GET", "/frame/1.png?exposure=1e9", b"").0, 400);
    assert_eq!(request(&addr, "GET", "/pixel?x=64&y=0", b"").0, 400);
    assert_eq!(request(&addr, "GET", "/pixel?x=a", b"").0, 400);
    assert_eq!(control(&addr, "launch", b""), 404);
    assert_eq!(control(&addr, "stop", &[b'x'; 4096]), 413);
    assert_eq!(
        request(&addr, "POST", "/control/stop", b"").0,
        403,
        "no control header: another origin's page"
    );
    assert_eq!(foreign_host(&addr), 403, "another host name: DNS rebinding");
    let streams: Vec<Result<Events, u16>> = (0..16).map(|_| Events::open(&addr)).collect();
    assert!(streams.iter().all(Result::is_ok), "a new stream takes the oldest one's slot");
    drop((streams, events));
    let later = Events::open(&addr).unwrap().frame_after(second);
    assert!(child.try_wait().unwrap().is_none(), "the render goes on");

    // Stop and save: exit 0 with the image written.
    assert_eq!(control(&addr, "stop", b""), 204);
    assert_eq!(wait(&mut child), Some(0));
    let image = radiant::io::read_exr(&dir.join("out.exr")).unwrap();
    assert_eq!((image.width, image.height), (64, 64));
    assert!(image.mean().r > 0.0 && later > second);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn radiosity_preview_shows_the_pass_and_interrupt_writes_the_outputs() {
    let dir = scratch("radiosity");
    let args = [
        "radiosity",
        "--builtin",
        "cornell-box",
        "--subdivide",
        "8",
        "--stop",
        "0",
        "--width",
        "32",
        "--height",
        "32",
        "--output",
        "box.png",
        "--serve",
        "127.0.0.1:0",
    ];
    let (mut child, addr) = start(&dir, &args);
    let mut events = Events::open(&addr).unwrap();
    let first = events.frame_after(0);
    let status = events.next();
    assert_eq!(status["pass"].as_str(), Some("radiosity"));
    assert!(status["shots"].as_u64().unwrap() >= 1 && status["unshot_fraction"].as_f64().unwrap() < 1.0);
    assert!(first >= 1);
    assert_eq!(control(&addr, "interrupt", b""), 204);
    assert_eq!(wait(&mut child), Some(0), "an interrupt from the page is a normal end");
    assert!(dir.join("box.png").is_file());
    assert!(!dir.join("radiosity.ckpt").exists(), "no checkpoint unless asked");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn status(addr: &str) -> serde_json::Value {
    let (code, _, body) = request(addr, "GET", "/status", b"");
    assert_eq!(code, 200);
    serde_json::from_slice(&body).unwrap()
}

/// Pause holds the render between waves (the wave in flight finishes);
/// resume lets it go on; Ctrl-C (SIGINT) still stops a paused render with
/// the image written and exit code 130.
#[test]
fn pause_holds_the_render_and_ctrl_c_still_stops_it() {
    let dir = scratch("pause");
    let args =
        ["render", "--serve", "127.0.0.1:0", "--width", "16", "--height", "16", "--time", "60", "-o", "p"];
    let (mut child, addr) = start(&dir, &args);
    Events::open(&addr).unwrap().frame_after(0);
    assert_eq!(control(&addr, "pause", b""), 204);
    // The wave in flight (at most 64 spp of 16 x 16 pixels, ~16k samples:
    // tens of ms here) finishes, then the sample count holds.
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut held = status(&addr);
    loop {
        std::thread::sleep(Duration::from_millis(400));
        let now = status(&addr);
        if now["spp"] == held["spp"] {
            break;
        }
        assert!(Instant::now() < deadline, "pause did not hold the render");
        held = now;
    }
    assert_eq!(held["paused"].as_bool(), Some(true));
    std::thread::sleep(Duration::from_millis(600));
    assert_eq!(status(&addr)["spp"], held["spp"], "no samples while paused");
    assert_eq!(control(&addr, "resume", b""), 204);
    let deadline = Instant::now() + Duration::from_secs(10);
    while status(&addr)["spp"] == held["spp"] {
        assert!(Instant::now() < deadline, "resume did not restart the render");
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(control(&addr, "pause", b""), 204);
    std::thread::sleep(Duration::from_millis(600));
    let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    assert_eq!(wait(&mut child), Some(130));
    assert!(dir.join("p.exr").is_file() && dir.join("p.png").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_non_loopback_address_needs_serve_public() {
    let dir = scratch("public");
    let out = Command::new(env!("CARGO_BIN_EXE_radiant"))
        .current_dir(&dir)
        .args(["render", "--width", "8", "--height", "8", "--spp", "1", "--serve", "0.0.0.0:0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--serve-public"));
    assert!(!dir.join("radiant.exr").exists(), "nothing rendered");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Raw bytes to the server; the status of the reply (0 when the server
/// closed the connection without one).
fn raw(addr: &str, bytes: &[u8]) -> u16 {
    let mut stream = TcpStream::connect(addr).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    stream.write_all(bytes).unwrap();
    let mut reply = Vec::new();
    let _ = stream.read_to_end(&mut reply);
    let reply = String::from_utf8_lossy(&reply);
    reply.split(' ').nth(1).and_then(|c| c.parse().ok()).unwrap_or(0)
}

fn render_preview(name: &str) -> (PathBuf, Child, String) {
    let dir = scratch(name);
    let args =
        ["render", "--serve", "127.0.0.1:0", "--width", "16", "--height", "16", "--time", "120", "-o", "p"];
    let (child, addr) = start(&dir, &args);
    (dir, child, addr)
}

fn end(dir: PathBuf, mut child: Child, addr: &str) {
    assert_eq!(control(addr, "stop", b""), 204);
    assert_eq!(wait(&mut child), Some(0));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// RFC 9110 7.2 / RFC 9112 3.2: a request with two Host headers, or one
/// that disagrees with an absolute target, is 400 (it was 200 when the
/// first was ours).
#[test]
fn regression_row12_duplicate_or_conflicting_host_is_400() {
    let (dir, child, addr) = render_preview("row12");
    let two = format!("GET / HTTP/1.1\r\nHost: {addr}\r\nHost: evil.example\r\nConnection: close\r\n\r\n");
    assert_eq!(raw(&addr, two.as_bytes()), 400);
    let same_twice = format!("GET / HTTP/1.1\r\nHost: {addr}\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    assert_eq!(raw(&addr, same_twice.as_bytes()), 400);
    let target = format!("GET http://evil.example/ HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    assert_eq!(raw(&addr, target.as_bytes()), 400);
    let absolute = format!("GET http://{addr}/ HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    assert_eq!(raw(&addr, absolute.as_bytes()), 200);
    end(dir, child, &addr);
}

/// A page of another origin cannot open streams, fetch frames or send
/// controls; clients holding every stream slot cannot lock the page out
/// (the newest stream takes the oldest's slot).
#[test]
fn regression_row13_origin_checked_and_streams_not_exhausted() {
    let (dir, child, addr) = render_preview("row13");
    let foreign = "Origin: http://evil.example\r\n";
    let own = format!("Origin: http://{addr}\r\n");
    assert_eq!(request_with(&addr, "GET", "/events", foreign, b"").0, 403);
    assert_eq!(request_with(&addr, "GET", "/status", foreign, b"").0, 403);
    assert_eq!(request_with(&addr, "GET", "/status", "Origin: null\r\n", b"").0, 403);
    let header = format!("{foreign}x-radiant-control: 1\r\n");
    assert_eq!(request_with(&addr, "POST", "/control/stop", &header, b"").0, 403);
    assert_eq!(request_with(&addr, "GET", "/status", &own, b"").0, 200);
    // Another local client holds all 16 slots; the page still gets a
    // stream, and the oldest of the others is ended.
    let mut held: Vec<Events> = (0..16).map(|_| Events::open(&addr).unwrap()).collect();
    let mut page = Events::open(&addr).expect("the page's own stream");
    assert!(page.next()["pass"].is_string());
    let oldest = &mut held[0];
    let mut line = String::new();
    let closed = loop {
        line.clear();
        match oldest.reader.read_line(&mut line) {
            Ok(0) | Err(_) => break true,
            Ok(_) if line.trim() == "0" => break true, // the chunked body's end
            Ok(_) => continue,
        }
    };
    assert!(closed, "the oldest stream was not ended");
    end(dir, child, &addr);
}

/// Every route limits its body (GET / with 1 MB was 200), a huge
/// Content-Length is refused at once rather than waited for, and slow or
/// idle connections are closed after the header timeout, so 50 of them do
/// not keep the page from being served.
#[test]
fn regression_row14_request_limits_and_timeouts() {
    let (dir, child, addr) = render_preview("row14");
    assert_eq!(request(&addr, "GET", "/", &vec![b'x'; 1 << 20]).0, 413);
    assert_eq!(request(&addr, "GET", "/status", &[b'x'; 2048]).0, 413);
    let huge = format!("GET / HTTP/1.1\r\nHost: {addr}\r\nContent-Length: 99999999999\r\n\r\n");
    let start = Instant::now();
    assert_eq!(raw(&addr, huge.as_bytes()), 413);
    assert!(start.elapsed() < Duration::from_secs(10), "waited for the body");
    // A body that never comes: 408 after the body timeout.
    let slow_body = format!(
        "POST /control/pause HTTP/1.1\r\nHost: {addr}\r\nx-radiant-control: 1\r\nContent-Length: 10\r\n\r\nab"
    );
    assert_eq!(raw(&addr, slow_body.as_bytes()), 408);
    // 50 slowloris connections: the page is served meanwhile, and they are
    // closed once the head timeout passes.
    let slow: Vec<TcpStream> = (0..50)
        .map(|_| {
            let mut s = TcpStream::connect(&addr).unwrap();
            write!(s, "GET / HTTP/1.1\r\nHost: {addr}\r\nX-Slow: ").unwrap();
            s
        })
        .collect();
    assert_eq!(request(&addr, "GET", "/", b"").0, 200);
    let start = Instant::now();
    for mut s in slow {
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        let mut buf = [0u8; 256];
        while matches!(s.read(&mut buf), Ok(n) if n > 0) {}
    }
    assert!(start.elapsed() < Duration::from_secs(25), "slow connections were kept {:?}", start.elapsed());
    end(dir, child, &addr);
}
