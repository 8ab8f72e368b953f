//! Where `ipmc track` gets its frames: a folder of PNG/JPEG images (times from the names,
//! an index CSV or a rate), an MJPEG file, pipe (`mjpeg:-`) or HTTP stream
//! (`mjpeg:http://HOST:PORT/PATH`, the multipart stream of IP cameras and `mjpg-streamer`),
//! or a V4L2 camera (`camera:/dev/video0`). Live sources stamp frames on arrival.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use ipmc_track::source::{frame_times, MjpegSplitter, Timing};
use ipmc_track::Frame;

/// One frame as read: decoded, or the reason it could not be.
pub struct Item {
    /// The frame's name (file name or stream index).
    pub name: String,
    /// Capture time, s.
    pub t_s: f64,
    /// The frame, or why it is unreadable.
    pub frame: Result<Frame, String>,
    /// When the frame's bytes were in hand (for the latency).
    pub arrived: Instant,
}

/// A frame source.
pub enum Source {
    /// Image files with their times.
    Folder(std::vec::IntoIter<(PathBuf, f64)>),
    /// An MJPEG stream; frame times from a rate, or from arrival.
    Mjpeg {
        splitter: MjpegSplitter<Box<dyn Read + Send>>,
        name: String,
        rate: Option<f64>,
        index: usize,
        t0: Instant,
        ended: bool,
    },
    /// A live camera.
    #[cfg(target_os = "linux")]
    Camera(Box<ipmc_track::source::Camera>),
}

/// What `--time` said.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeSpec {
    /// fps:N, name:UNIT.
    Fixed(Timing),
    /// index:FILE.csv.
    Index(PathBuf),
    /// clock: arrival time.
    Clock,
}

impl std::str::FromStr for TimeSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        if s == "clock" {
            return Ok(TimeSpec::Clock);
        }
        if let Some(f) = s.strip_prefix("index:") {
            return Ok(TimeSpec::Index(PathBuf::from(f)));
        }
        s.parse::<Timing>()
            .map(TimeSpec::Fixed)
            .map_err(|e| format!("{e} or clock"))
    }
}

impl Source {
    /// Opens `spec` with the times of `time`.
    pub fn open(spec: &str, time: Option<&TimeSpec>) -> anyhow::Result<Source> {
        if let Some(dev) = spec.strip_prefix("camera:") {
            return open_camera(dev);
        }
        let rate = match time {
            Some(TimeSpec::Fixed(Timing::Rate(f))) => Some(*f),
            _ => None,
        };
        if let Some(rest) = spec.strip_prefix("mjpeg:") {
            let (reader, name): (Box<dyn Read + Send>, String) = if rest == "-" {
                (Box::new(std::io::stdin()), "standard input".into())
            } else if let Some(url) = rest.strip_prefix("http://") {
                (http_get(url)?, format!("http://{url}"))
            } else {
                let f = std::fs::File::open(rest)
                    .with_context(|| format!("opening the MJPEG file {rest}"))?;
                (Box::new(std::io::BufReader::new(f)), rest.to_string())
            };
            return Ok(Source::Mjpeg {
                splitter: MjpegSplitter::new(reader, name.clone()),
                name,
                rate,
                index: 0,
                t0: Instant::now(),
                ended: false,
            });
        }
        let path = Path::new(spec);
        if path.is_file() && matches!(ext(path).as_str(), "mjpeg" | "mjpg") {
            return Source::open(&format!("mjpeg:{spec}"), time);
        }
        if !path.is_dir() {
            bail!("`{spec}` is not a folder of images, an .mjpeg file, mjpeg:-, mjpeg:http://..., or camera:/dev/videoN");
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(path)
            .with_context(|| format!("listing {spec}"))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| matches!(ext(p).as_str(), "png" | "jpg" | "jpeg"))
            .collect();
        files.sort_by_key(|p| natural_key(p));
        if files.is_empty() {
            bail!("{spec}: no .png, .jpg or .jpeg files in the folder");
        }
        let names: Vec<String> = files
            .iter()
            .map(|p| {
                p.file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        let timing = match time {
            None => Timing::Rate(3.0),
            Some(TimeSpec::Fixed(t)) => t.clone(),
            Some(TimeSpec::Index(f)) => Timing::Index(
                std::fs::read_to_string(f).with_context(|| format!("reading the index {}", f.display()))?,
            ),
            Some(TimeSpec::Clock) => bail!("--time clock is for live sources; a folder needs fps:N, name:UNIT or index:FILE.csv"),
        };
        let times =
            frame_times(&names, &timing).with_context(|| format!("frame times of {spec}"))?;
        Ok(Source::Folder(
            files.into_iter().zip(times).collect::<Vec<_>>().into_iter(),
        ))
    }

    /// Whether frames are paced by the source itself (camera, network, pipe).
    pub fn is_live(&self) -> bool {
        match self {
            Source::Folder(_) => false,
            Source::Mjpeg { rate, .. } => rate.is_none(),
            #[cfg(target_os = "linux")]
            Source::Camera(_) => true,
        }
    }

    /// The next frame; `None` at the end. Errors end the run (a broken stream); an
    /// undecodable frame is an `Item` with an `Err` frame, and tracking goes on.
    pub fn next_item(&mut self) -> anyhow::Result<Option<Item>> {
        match self {
            Source::Folder(it) => {
                let Some((path, t_s)) = it.next() else {
                    return Ok(None);
                };
                let name = path.display().to_string();
                let frame = std::fs::read(&path)
                    .map_err(|e| format!("cannot read: {e}"))
                    .and_then(|b| Frame::decode(&b, &name).map_err(|e| e.to_string()));
                Ok(Some(Item {
                    name,
                    t_s,
                    frame,
                    arrived: Instant::now(),
                }))
            }
            Source::Mjpeg {
                splitter,
                name,
                rate,
                index,
                t0,
                ended,
            } => {
                if *ended {
                    return Ok(None);
                }
                let jpeg = splitter.next_jpeg();
                let arrived = Instant::now();
                let k = *index;
                *index += 1;
                let t_s = rate.map_or(t0.elapsed().as_secs_f64(), |f| k as f64 / f);
                let label = format!("{name} #{k}");
                match jpeg {
                    Ok(None) => Ok(None),
                    Ok(Some(bytes)) => Ok(Some(Item {
                        frame: Frame::decode(&bytes, &label).map_err(|e| e.to_string()),
                        name: label,
                        t_s,
                        arrived,
                    })),
                    Err(e) => {
                        // A truncated tail or a broken pipe: report this frame, then end.
                        *ended = true;
                        Ok(Some(Item {
                            name: label,
                            t_s,
                            frame: Err(e.to_string()),
                            arrived,
                        }))
                    }
                }
            }
            #[cfg(target_os = "linux")]
            Source::Camera(cam) => {
                let (frame, t_s) = cam.next_frame()?;
                Ok(Some(Item {
                    name: "camera".into(),
                    t_s,
                    frame: Ok(frame),
                    arrived: Instant::now(),
                }))
            }
        }
    }
}

#[cfg(target_os = "linux")]
fn open_camera(dev: &str) -> anyhow::Result<Source> {
    let cam = ipmc_track::source::Camera::open(Path::new(dev), 640, 480)?;
    Ok(Source::Camera(Box::new(cam)))
}

#[cfg(not(target_os = "linux"))]
fn open_camera(dev: &str) -> anyhow::Result<Source> {
    bail!("camera:{dev}: live capture is V4L2, Linux only; record an MJPEG stream and use mjpeg:")
}

fn ext(p: &Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Sort key that orders `f_2.png` before `f_10.png`.
fn natural_key(p: &Path) -> Vec<(String, u64)> {
    let s = p
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let mut out = Vec::new();
    let mut text = String::new();
    let mut num: Option<u64> = None;
    for c in s.chars() {
        if let Some(d) = c.to_digit(10) {
            num = Some(num.unwrap_or(0).saturating_mul(10).saturating_add(d as u64));
        } else {
            if let Some(n) = num.take() {
                out.push((std::mem::take(&mut text), n));
            }
            text.push(c);
        }
    }
    out.push((text, num.unwrap_or(0)));
    out
}

/// Opens an HTTP GET stream (no TLS: IP cameras and mjpg-streamer on the lab network).
fn http_get(url: &str) -> anyhow::Result<Box<dyn Read + Send>> {
    let (host, path) = url
        .split_once('/')
        .map_or((url, "/".to_string()), |(h, p)| (h, format!("/{p}")));
    let mut s = TcpStream::connect(host).with_context(|| format!("connecting to http://{host}"))?;
    write!(s, "GET {path} HTTP/1.0\r\nHost: {host}\r\n\r\n")
        .with_context(|| format!("requesting http://{url}"))?;
    Ok(Box::new(std::io::BufReader::new(s)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_order_and_time_specs() {
        let mut v = [PathBuf::from("f_10.png"), PathBuf::from("f_2.png")];
        v.sort_by_key(|p| natural_key(p));
        assert_eq!(v[0], PathBuf::from("f_2.png"));
        assert_eq!("clock".parse::<TimeSpec>().unwrap(), TimeSpec::Clock);
        assert!("fps:x".parse::<TimeSpec>().is_err());
    }
}
