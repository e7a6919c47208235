// The viewer's HTTP server (`robohop serve`): ViewerApi behind cpp-httplib
// (the only translation unit that includes httplib.h), with bounded request
// sizes, timeouts and a thread pool. See viewer_api.h for the routes.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "robohop/server/viewer_api.h"

namespace robohop::server {

struct ServerOptions {
  std::string host = "127.0.0.1";  // address to bind; loopback unless said otherwise
  int port = 8080;                 // [0, 65535]; 0 = any free port (see HttpServer::port)
  int threads = 16;                // worker threads, [1, 256]
  int read_timeout_s = 5;          // per request read / write, [1, 600]
  int keep_alive_s = 2;            // idle keep-alive connections closed after, [1, 600]
  int listen_backlog = 1024;       // pending connections the kernel queues, [1, 65535]

  bool IsValid(std::string* error) const;
};

// Whether `host` names the loopback interface (127.0.0.0/8, ::1, localhost).
bool IsLoopbackHost(const std::string& host);

class HttpServer {
 public:
  // Binds `options.host`:`options.port` (throws robohop::Error naming them
  // when that fails or the options are invalid). Request bodies over
  // api.options().max_upload_bytes are refused with 413. `api` must outlive
  // the server. When bound to loopback, requests whose Host header names
  // another host are refused (403: no DNS rebinding).
  HttpServer(const ViewerApi& api, const ServerOptions& options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  int port() const;  // the bound port
  // Serves until Stop(); returns false when the listening socket failed.
  bool Run();
  // Thread-safe; Run() returns after the requests in flight are answered.
  // A no-op until Run() is serving (IsRunning()): cpp-httplib ignores a
  // stop that comes before its listen loop.
  void Stop();
  bool IsRunning() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs `server` until SIGINT or SIGTERM (handlers installed meanwhile,
// then the previous ones restored: the signal only wakes a thread that
// stops the server, which answers the requests in flight); returns the
// signal number, or 0 when the server ended by itself. `on_ready` runs once
// the handlers are in place, just before serving. One at a time.
int RunUntilSignal(HttpServer& server, const std::function<void()>& on_ready = {});

}  // namespace robohop::server
