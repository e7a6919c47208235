// The viewer's HTTP server (`robohop serve`): ViewerApi behind cpp-httplib
// (the only translation unit that includes httplib.h). Our own loop owns the
// sockets: one thread reads every connection (poll) until it holds a
// complete request, under size limits and deadlines; the worker threads only
// answer complete requests (cpp-httplib parses and routes them), so clients
// that send slowly or never finish hold no worker. See viewer_api.h for the
// routes.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "robohop/server/viewer_api.h"

namespace robohop::server {

// Each line of a request (the request line, each header) is at most this,
// CRLF included: a longer request line is answered 414, a longer header 431.
constexpr std::size_t kMaxRequestLineBytes = 8192;

struct ServerOptions {
  std::string host = "127.0.0.1";  // address to bind; loopback unless said otherwise
  int port = 8080;                 // [0, 65535]; 0 = any free port (see HttpServer::port)
  int threads = 16;                // worker threads answering complete requests, [1, 256]
  // A request whose bytes pause this long is answered 408; so is a client
  // that reads its answer slower (no write progress this long). [1, 600]
  int read_timeout_s = 5;
  // The whole request (request line, headers, body) must arrive within
  // this of its first byte, and its answer be written within this: else
  // 408 / the connection is closed. [1, 3600]
  int request_timeout_s = 30;
  int keep_alive_s = 2;            // connections with no request begun closed after, [1, 600]
  int listen_backlog = 1024;       // pending connections the kernel queues, [1, 65535]
  // Open connections at once; more wait in the listen queue. [1, 1000]
  int max_connections = 512;
  // Request line and headers in all, bytes, and header lines (431 beyond).
  std::size_t max_header_bytes = 64u << 10;  // [1 KiB, 1 MiB]
  int max_header_lines = 100;                // [1, 10000]
  // Bodies held at once (being received or answered), bytes, in all: a
  // request whose Content-Length does not fit beside the others is answered
  // 503 (at least one upload of the largest size always fits).
  // [1 MiB, 16 GiB]
  std::size_t max_body_buffer_bytes = std::size_t{256} << 20;

  // The fields, once (core/fields.h): `robohop serve --host`, --port,
  // --threads, --read-timeout-s, --request-timeout-s (today's
  // --request-timeout), ... derive from it.
  template <class V>
  void Describe(V& v) {
    using fields::In;
    v(host, {.name = "host", .doc = "address to bind (loopback by default; another address warns: no authentication)"});
    v(port, {.name = "port", .range = In(0, 65535), .doc = "TCP port (0: any free port, printed)"});
    v(threads, {.name = "threads", .range = In(1, 256), .doc = "worker threads (answering complete requests)"});
    v(read_timeout_s, {.name = "read_timeout_s", .range = In(1, 600), .unit = "s",
                       .doc = "a request whose bytes pause this long, or an answer read this slowly: 408"});
    v(request_timeout_s, {.name = "request_timeout_s", .range = In(1, 3600), .unit = "s",
                          .doc = "time a request may take to arrive (from its first byte), and its answer to be "
                                 "written; 408 after",
                          .alias = "request_timeout"});
    v(keep_alive_s, {.name = "keep_alive_s", .range = In(1, 600), .unit = "s",
                     .doc = "connections with no request begun are closed after this"});
    v(listen_backlog, {.name = "listen_backlog", .range = In(1, 65535), .doc = "pending connections the kernel queues"});
    v(max_connections, {.name = "max_connections", .range = In(1, 1000),
                        .doc = "open connections at once; more wait in the listen queue"});
    v(max_header_bytes, {.name = "max_header_bytes", .range = In(1 << 10, 1 << 20), .unit = "bytes",
                         .doc = "request line and headers in all (431 beyond)"});
    v(max_header_lines, {.name = "max_header_lines", .range = In(1, 10000), .doc = "header lines (431 beyond)"});
    v(max_body_buffer_bytes, {.name = "max_body_buffer_bytes", .range = In(1 << 20, 16.0 * (1 << 30)), .unit = "bytes",
                              .doc = "request bodies held at once, in all (503 beyond; one upload of the largest "
                                     "size always fits)"});
  }
  // The declared ranges, and a host.
  bool IsValid(std::string* error) const;
};

// Whether the bind address `host` is the loopback interface: a literal
// 127.0.0.0/8 IPv4 address, ::1 ([::1]) or localhost.
bool IsLoopbackHost(const std::string& host);
// Whether a Host header names the loopback interface: a literal 127/8 IPv4
// address, `localhost` or `[::1]`, each with an optional :port. Names that
// merely begin like one ("127.evil.example") may resolve anywhere: no.
bool IsLoopbackHostHeader(const std::string& value);

class HttpServer {
 public:
  // Binds `options.host`:`options.port` (throws robohop::Error naming them
  // when that fails or the options are invalid). Request bodies over
  // api.options().max_upload_bytes are refused with 413 as soon as the
  // Content-Length says so. `api` must outlive the server. When bound to
  // loopback, requests whose Host header names another host are refused
  // (403: no DNS rebinding).
  HttpServer(const ViewerApi& api, const ServerOptions& options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const;  // the bound port
  // Serves until Stop(); returns false when the listening socket failed.
  // Once only.
  bool Run();
  // Thread-safe, at any time (before Run() too: Run() then returns at
  // once). Run() stops accepting, answers the complete requests already
  // received (those the kernel has queued too, and pipelined ones), closes
  // the connections whose request is unfinished or not begun without
  // waiting for them, and returns once the answers are written (a client
  // reading them slowly gets 2 s more).
  void Stop();
  bool IsRunning() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs `server` until SIGINT or SIGTERM (handlers installed meanwhile,
// then the previous ones restored: the signal only wakes a thread that
// calls Stop()); returns the signal number, or 0 when the server ended by
// itself. `on_ready` runs once the handlers are in place, just before
// serving. One at a time.
int RunUntilSignal(HttpServer& server, const std::function<void()>& on_ready = {});

}  // namespace robohop::server
