// cpp-httplib glue for the viewer (the only TU including httplib.h).
#include "robohop/server/http_server.h"

#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include <atomic>
#include <chrono>
#include <functional>
#include <thread>

#include <httplib.h>

#include "robohop/core/error.h"

namespace robohop::server {

bool ServerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (host.empty()) return fail("host must not be empty");
  if (port < 0 || port > 65535) return fail("port must be in [0, 65535]");
  if (threads < 1 || threads > 256) return fail("threads must be in [1, 256]");
  if (read_timeout_s < 1 || read_timeout_s > 600) return fail("read_timeout_s must be in [1, 600]");
  if (keep_alive_s < 1 || keep_alive_s > 600) return fail("keep_alive_s must be in [1, 600]");
  if (listen_backlog < 1 || listen_backlog > 65535) return fail("listen_backlog must be in [1, 65535]");
  return true;
}

bool IsLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

namespace {

// httplib::Server with a deeper listen queue: 0.11 listens with a backlog
// of 5, which drops connections under a burst of clients; listen(2) again
// on the bound socket raises it.
class Server : public httplib::Server {
 public:
  void SetBacklog(int backlog) { ::listen(svr_sock_, backlog); }
};

// The host part of a Host header ("127.0.0.1:8080" -> "127.0.0.1",
// "[::1]:80" -> "::1").
std::string HostOfHeader(const std::string& h) {
  if (!h.empty() && h[0] == '[') {
    const auto end = h.find(']');
    return end == std::string::npos ? h : h.substr(1, end - 1);
  }
  return h.substr(0, h.find(':'));
}

}  // namespace

struct HttpServer::Impl {
  Server http;
  int port = 0;
};

HttpServer::HttpServer(const ViewerApi& api, const ServerOptions& options) : impl_(std::make_unique<Impl>()) {
  RequireValid(options, "serve");
  httplib::Server& s = impl_->http;
  const bool loopback = IsLoopbackHost(options.host);
  auto handle = [&api, loopback](const httplib::Request& req, httplib::Response& res) {
    ApiResponse r;
    if (loopback && req.has_header("Host") && !IsLoopbackHost(HostOfHeader(req.get_header_value("Host")))) {
      r = ErrorResponse(403, "this server answers requests to its loopback address only");
    } else {
      std::map<std::string, std::string> params;
      for (const auto& [k, v] : req.params) params.emplace(k, v);  // the first value of each
      r = api.Handle(req.method, req.path, params, req.body);
    }
    res.status = r.status;
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Cache-Control", "no-store");
    if (r.content_type.rfind("text/html", 0) == 0)
      res.set_header("Content-Security-Policy", "default-src 'self'; img-src 'self' blob: data:");
    res.set_content(std::move(r.body), r.content_type.c_str());
  };
  // Every path and method goes to the API, which routes (and refuses).
  s.Get(".*", handle);
  s.Post(".*", handle);
  s.Put(".*", handle);
  s.Patch(".*", handle);
  s.Delete(".*", handle);
  s.Options(".*", handle);
  // httplib's own refusals (too large, bad request line, no handler): a
  // JSON body too.
  const std::string too_large = "request too large: POST an image's bytes (Content-Type application/octet-stream "
                                "or image/*, not a form) of at most " +
                                std::to_string(api.options().max_upload_bytes) + " bytes";
  s.set_error_handler([too_large](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string why = res.status == 413 ? too_large : res.status == 414 ? "URI too long" : "bad request";
    res.set_content(ErrorResponse(res.status, why).body, "application/json");
  });
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    res.status = 500;
    res.set_content(ErrorResponse(500, "internal error").body, "application/json");
  });
  // Headers and body go out in separate writes: without TCP_NODELAY, Nagle
  // and the client's delayed ACK hold the body back ~40 ms on keep-alive.
  s.set_tcp_nodelay(true);
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, which lets a
  // second server bind the same port and take half of its connections.
  s.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  s.set_payload_max_length(api.options().max_upload_bytes);
  s.set_read_timeout(options.read_timeout_s, 0);
  s.set_write_timeout(options.read_timeout_s, 0);
  s.set_keep_alive_timeout(options.keep_alive_s);
  s.set_keep_alive_max_count(100);
  const int threads = options.threads;
  s.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  if (options.port == 0) {
    impl_->port = s.bind_to_any_port(options.host);
    Require(impl_->port > 0, "serve: cannot bind " + options.host + " (any port)");
  } else {
    Require(s.bind_to_port(options.host, options.port),
            "serve: cannot bind " + options.host + ":" + std::to_string(options.port) +
                " (in use, or not an address of this machine?)");
    impl_->port = options.port;
  }
  impl_->http.SetBacklog(options.listen_backlog);
}

HttpServer::~HttpServer() { Stop(); }

int HttpServer::port() const { return impl_->port; }

bool HttpServer::Run() { return impl_->http.listen_after_bind(); }

void HttpServer::Stop() { impl_->http.stop(); }

bool HttpServer::IsRunning() const { return impl_->http.is_running(); }

namespace {

// The self-pipe of RunUntilSignal: the handler only writes the signal's
// number (async-signal-safe); a thread reads it and stops the server.
int g_signal_pipe[2] = {-1, -1};

extern "C" void OnStopSignal(int sig) {
  const int saved = errno;
  const unsigned char b = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t n = ::write(g_signal_pipe[1], &b, 1);
  errno = saved;
}

}  // namespace

int RunUntilSignal(HttpServer& server, const std::function<void()>& on_ready) {
  Require(g_signal_pipe[0] < 0 && ::pipe(g_signal_pipe) == 0, "serve: cannot make the signal pipe");
  struct sigaction action {}, old_int{}, old_term{};
  action.sa_handler = &OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);
  std::atomic<int> got{0};
  std::atomic<bool> returned{false};
  std::thread waiter([&] {
    unsigned char b = 0;
    ssize_t n;
    while ((n = ::read(g_signal_pipe[0], &b, 1)) < 0 && errno == EINTR) {
    }
    if (n == 1 && b != 0) {
      got = b;
      // A signal right after on_ready() can come before Run() serves, when
      // Stop() would be ignored and Run() never return: wait until it serves
      // (or has returned) first.
      while (!returned && !server.IsRunning()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      if (!returned) server.Stop();
    }
  });
  if (on_ready) on_ready();
  server.Run();
  returned = true;
  const unsigned char zero = 0;
  [[maybe_unused]] const ssize_t n = ::write(g_signal_pipe[1], &zero, 1);  // wakes the waiter if no signal came
  waiter.join();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  ::close(g_signal_pipe[0]);
  ::close(g_signal_pipe[1]);
  g_signal_pipe[0] = g_signal_pipe[1] = -1;
  return got;
}

}  // namespace robohop::server
