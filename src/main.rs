//! The satrack server: parse the configuration, start logging, serve.

use std::io::{Read, Write};
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, TcpStream};
use std::time::Duration;

use clap::Parser;
use satrack::api::http::serve;
use satrack::config::{Command, Config, LogFormat};
use tracing_subscriber::EnvFilter;

fn main() -> std::process::ExitCode {
    let config = Config::parse();
    if config.command == Some(Command::Healthcheck) {
        return healthcheck(config.admin_bind.unwrap_or(config.bind));
    }
    if let Some(Command::Drive(args)) = &config.command {
        return drive(args);
    }
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    match config.log_format {
        LogFormat::Text => tracing_subscriber::fmt().with_env_filter(filter).init(),
        LogFormat::Json => tracing_subscriber::fmt().json().with_env_filter(filter).init(),
    }
    // A panic (caught, and answered 500, by the request's work) is logged in the
    // configured format, with its message and place, not as bare text on stderr.
    std::panic::set_hook(Box::new(|info| tracing::error!(panic = %info, "panic")));
    if let Err(message) = config.validate() {
        tracing::error!("invalid configuration: {message}");
        return std::process::ExitCode::from(2);
    }
    let runtime = match tokio::runtime::Builder::new_multi_thread().enable_all().build() {
        Ok(runtime) => runtime,
        Err(error) => {
            tracing::error!("cannot start the runtime: {error}");
            return std::process::ExitCode::FAILURE;
        }
    };
    let code = runtime.block_on(run(config));
    // Computations of requests cut off at the drain deadline may still run on
    // blocking threads; waiting for them would unbound the exit.
    runtime.shutdown_background();
    code
}

async fn run(config: Config) -> std::process::ExitCode {
    let listener = match tokio::net::TcpListener::bind(config.bind).await {
        Ok(listener) => listener,
        Err(error) => {
            tracing::error!("cannot listen on {}: {error}", config.bind);
            return std::process::ExitCode::FAILURE;
        }
    };
    tracing::info!("satrack listening on http://{}", config.bind);
    let settings = serve::Settings::new(&config);
    let (stop, stopped) = tokio::sync::watch::channel(false);
    let stopping = move || {
        let mut stopped = stopped.clone();
        async move { drop(stopped.wait_for(|stopped| *stopped).await) }
    };
    // Probes and scrapes on a listener of their own: its connections and
    // timeouts are not the public port's, so a flood there cannot fail them.
    let admin = match config.admin_bind {
        None => None,
        Some(address) => match tokio::net::TcpListener::bind(address).await {
            Ok(admin) => {
                tracing::info!("admin (/healthz, /metrics) listening on http://{address}");
                let settings = serve::Settings { max_connections: satrack::api::ADMIN_CONNECTIONS, ..settings };
                Some(tokio::spawn(serve::serve(admin, satrack::api::admin_app(&config), settings, stopping())))
            }
            Err(error) => {
                tracing::error!("cannot listen on {address}: {error}");
                return std::process::ExitCode::FAILURE;
            }
        },
    };
    let public = serve::serve(listener, satrack::api::app(&config), settings, stopping());
    tokio::pin!(public);
    tokio::select! {
        () = &mut public => {}
        () = serve::shutdown_signal() => {
            tracing::info!("shutdown signal received, draining in-flight requests");
            let _ = stop.send(true);
            public.await;
        }
    }
    let _ = stop.send(true);
    if let Some(admin) = admin {
        let _ = admin.await;
    }
    tracing::info!("shut down cleanly");
    std::process::ExitCode::SUCCESS
}

/// `satrack drive`: 0 when the stream ends or a signal stops it, 1 with
/// the reason on standard error otherwise.
fn drive(args: &satrack::config::DriveArgs) -> std::process::ExitCode {
    let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(runtime) => runtime,
        Err(error) => {
            eprintln!("satrack drive: cannot start the runtime: {error}");
            return std::process::ExitCode::FAILURE;
        }
    };
    match runtime.block_on(satrack::drive::run(args)) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("satrack drive: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// GET /healthz on the server listening at `bind` (its loopback when it listens
/// on every address); success when it answers 200 within 3 s.
fn healthcheck(bind: SocketAddr) -> std::process::ExitCode {
    let ip = match bind.ip() {
        IpAddr::V4(ip) if ip.is_unspecified() => IpAddr::V4(Ipv4Addr::LOCALHOST),
        IpAddr::V6(ip) if ip.is_unspecified() => IpAddr::V6(Ipv6Addr::LOCALHOST),
        ip => ip,
    };
    let address = SocketAddr::new(ip, bind.port());
    let timeout = Duration::from_secs(3);
    let answer = TcpStream::connect_timeout(&address, timeout).and_then(|mut stream| {
        stream.set_read_timeout(Some(timeout))?;
        stream.set_write_timeout(Some(timeout))?;
        stream
            .write_all(format!("GET /healthz HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\n\r\n").as_bytes())?;
        let mut head = [0u8; 12];
        stream.read_exact(&mut head)?;
        Ok(head)
    });
    match answer {
        Ok(head) if head.starts_with(b"HTTP/1.1 200") => std::process::ExitCode::SUCCESS,
        Ok(head) => {
            eprintln!("unhealthy: {}", String::from_utf8_lossy(&head));
            std::process::ExitCode::FAILURE
        }
        Err(error) => {
            eprintln!("unhealthy: {address}: {error}");
            std::process::ExitCode::FAILURE
        }
    }
}
