// The viewer's server: our connection loop, with cpp-httplib answering the
// complete requests (the only TU including httplib.h).
//
// cpp-httplib 0.11 (Debian 12) gives a worker thread to each connection
// from accept until it closes, creates its read buffer anew for each request
// (pipelined requests after the first are lost), has a per-read timeout but
// no deadline for a whole request, no limit on the number of headers, reads
// (or waits for) a body over the size limit before refusing it, and on stop
// drops the connections its queue holds. So here one thread (ReaderLoop)
// polls every connection and frames each request itself (FrameRequest:
// line, header and body limits checked as the bytes arrive); only a
// complete request goes to a worker, which hands it to httplib's
// process_request through a Stream over the buffered bytes (RequestStream).
#include "robohop/server/http_server.h"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

#include <httplib.h>

#include "robohop/core/error.h"

namespace robohop::server {

bool ServerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (host.empty()) return fail("host must not be empty");
  return fields::CheckRanges(*this, error);
}

namespace {

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

bool AllDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// A literal dotted-quad IPv4 address in 127.0.0.0/8: four decimal parts of
// 1-3 digits, each <= 255, no leading zeros (which inet_aton reads as octal).
bool IsLiteral127(std::string_view s) {
  int parts = 0;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = s.find('.', start);
    const std::string_view part = s.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start);
    if (!AllDigits(part) || part.size() > 3 || (part.size() > 1 && part[0] == '0')) return false;
    const int v = std::stoi(std::string(part));
    if (v > 255 || (parts == 0 && v != 127)) return false;
    ++parts;
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return parts == 4;
}

}  // namespace

bool IsLoopbackHost(const std::string& host) {
  return EqualsIgnoreCase(host, "localhost") || host == "::1" || host == "[::1]" || IsLiteral127(host);
}

bool IsLoopbackHostHeader(const std::string& value) {
  const std::string_view v = value;
  std::string_view rest;
  if (!v.empty() && v[0] == '[') {
    const std::size_t end = v.find(']');
    if (end == std::string_view::npos || v.substr(1, end - 1) != "::1") return false;
    rest = v.substr(end + 1);
  } else {
    const std::size_t colon = v.find(':');
    const std::string_view host = v.substr(0, colon);
    if (!EqualsIgnoreCase(host, "localhost") && !IsLiteral127(host)) return false;
    rest = colon == std::string_view::npos ? std::string_view() : v.substr(colon);
  }
  if (rest.empty()) return true;
  const std::string_view port = rest.substr(1);
  return rest[0] == ':' && AllDigits(port) && port.size() <= 5 && std::stoi(std::string(port)) <= 65535;
}

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr std::string_view kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
constexpr int kKeepAliveMaxCount = 100;           // requests per connection
constexpr auto kLinger = seconds(2);              // reading (discarding) after a refusal, before closing
constexpr auto kStopGrace = seconds(2);           // answers still being written when Stop() comes
constexpr std::size_t kReadChunk = 64u << 10;     // one recv
constexpr std::size_t kReadPerWake = 1u << 20;    // one connection's bytes per poll round (fairness)

// httplib::Server with its request processing (routing, handlers, the
// answer) callable on a Stream of ours.
class Server : public httplib::Server {
 public:
  bool Process(httplib::Stream& strm, bool close_connection, bool& connection_closed) {
    return process_request(strm, close_connection, connection_closed, nullptr);
  }
};

// How the request at the start of a connection's bytes stands.
struct Framing {
  enum State { kIncomplete, kBody, kComplete, kRefused } state = kIncomplete;
  std::size_t header_bytes = 0;  // request line and headers, through the blank line
  std::size_t body_bytes = 0;    // Content-Length (0 without)
  bool expect_continue = false;
  std::size_t line_start = 0;    // kIncomplete: where the unfinished line begins
  int status = 0;                // kRefused: the answer's status and message
  std::string message;
  std::size_t size() const { return header_bytes + body_bytes; }
};

struct Limits {
  std::size_t max_header_bytes = 0;
  int max_header_lines = 0;
  std::size_t max_body_bytes = 0;
  std::string too_large;  // what the body limit means to a client
  // Refuse (403) a Host header that does not name the loopback interface
  // (no DNS rebinding); a request without one is let through (HTTP/1.0).
  bool loopback_only = false;
};

Framing Refused(int status, std::string message) {
  Framing f;
  f.state = Framing::kRefused;
  f.status = status;
  f.message = std::move(message);
  return f;
}

std::string KiB(std::size_t bytes) { return std::to_string(bytes / 1024) + " KiB"; }

// Frames the request at the start of `in` (bytes received so far): its
// size once its headers are complete, or why it is refused. The limits are
// checked on incomplete requests too, so no client can make us buffer more.
// Bodies are delimited by Content-Length only (no Transfer-Encoding): what
// we frame is exactly what httplib reads, so nothing is read as a request
// that was sent as a body.
Framing FrameRequest(std::string_view in, const Limits& limits) {
  Framing f;
  std::size_t pos = 0;
  int lines = 0;  // header lines (after the request line)
  int hosts = 0;
  std::string_view content_length;
  for (;;) {
    const std::size_t eol = in.find("\r\n", pos);
    const std::size_t end = eol == std::string_view::npos ? in.size() : eol + 2;  // of this line, so far
    if (pos == 0 && end > kMaxRequestLineBytes)
      return Refused(414, "the request line is over " + KiB(kMaxRequestLineBytes));
    if (pos > 0 && end - pos > kMaxRequestLineBytes)
      return Refused(431, "a request header line is over " + KiB(kMaxRequestLineBytes));
    if (end > limits.max_header_bytes)
      return Refused(431, "the request line and headers are over " + KiB(limits.max_header_bytes) + " in all");
    if (eol == std::string_view::npos) {  // incomplete
      f.line_start = pos;
      return f;
    }
    if (pos > 0 && eol == pos) {                // the blank line: the headers are complete
      f.header_bytes = eol + 2;
      break;
    }
    if (pos > 0) {
      if (++lines > limits.max_header_lines)
        return Refused(431, "over " + std::to_string(limits.max_header_lines) + " request header lines");
      const std::string_view text = in.substr(pos, eol - pos);
      const std::size_t colon = text.find(':');
      if (colon != std::string_view::npos) {
        const std::string_view name = text.substr(0, colon);
        std::string_view value = text.substr(colon + 1);
        while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.remove_prefix(1);
        while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.remove_suffix(1);
        if (EqualsIgnoreCase(name, "Content-Length")) {
          if (!AllDigits(value))
            return Refused(400, "Content-Length '" + std::string(value.substr(0, 40)) + "' is not a byte count");
          if (!content_length.empty() && content_length != value)
            return Refused(400, "two different Content-Length headers");
          content_length = value;
        } else if (EqualsIgnoreCase(name, "Transfer-Encoding")) {
          return Refused(400, "Transfer-Encoding is not supported: send the body with a Content-Length");
        } else if (EqualsIgnoreCase(name, "Host")) {
          if (++hosts > 1) return Refused(400, "two Host headers");
          if (limits.loopback_only && !IsLoopbackHostHeader(std::string(value)))
            return Refused(403, "this server answers requests to its loopback address only (Host: 127.x.y.z, "
                                "localhost or [::1], with an optional port)");
        } else if (EqualsIgnoreCase(name, "Expect") && EqualsIgnoreCase(value, "100-continue")) {
          f.expect_continue = true;
        }
      }
    }
    pos = eol + 2;
  }
  if (!content_length.empty()) {
    const std::size_t first = content_length.find_first_not_of('0');
    const std::string_view digits = first == std::string_view::npos ? "0" : content_length.substr(first);
    // At most 15 digits: std::stoull cannot overflow.
    if (digits.size() <= 15) f.body_bytes = std::stoull(std::string(digits));
    if (digits.size() > 15 || f.body_bytes > limits.max_body_bytes)
      return Refused(413, "Content-Length " + std::string(content_length.substr(0, 40)) + " is over the limit: " +
                              limits.too_large);
  }
  f.state = in.size() >= f.size() ? Framing::kComplete : Framing::kBody;
  return f;
}

// How many bytes of empty lines (CRLF) begin `in`: ignored before a request
// line (RFC 9112 2.2; some clients send one after a body).
std::size_t BlankLines(std::string_view in) {
  std::size_t n = 0;
  while (in.substr(n, 2) == "\r\n") n += 2;
  return n;
}

const char* Reason(int status) {
  switch (status) {
    case 400: return "Bad Request";
    case 403: return "Forbidden";
    case 408: return "Request Timeout";
    case 413: return "Payload Too Large";
    case 414: return "URI Too Long";
    case 431: return "Request Header Fields Too Large";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

// A refusal from the connection loop: the JSON error, then the connection
// closes.
std::string ErrorAnswer(int status, const std::string& message) {
  const std::string body = ErrorResponse(status, message).body;
  return "HTTP/1.1 " + std::to_string(status) + " " + Reason(status) +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\nConnection: close\r\nX-Content-Type-Options: nosniff\r\nCache-Control: no-store\r\n\r\n" + body;
}

struct Connection {
  int fd = -1;
  std::string in;            // received, not yet answered
  Framing frame;             // of the request at the start of `in`
  Clock::time_point idle_deadline;     // `in` empty: closed then
  Clock::time_point read_deadline;     // `in` not empty: 408 when no byte came by then
  Clock::time_point request_deadline;  // `in` not empty: 408 when incomplete by then
  bool continue_sent = false;
  bool draining = false;     // refused: reading and discarding until linger_deadline
  Clock::time_point linger_deadline;
  int requests = 0;
  std::size_t reserved = 0;  // of Impl::body_budget, for the body in `in`
};

// The bytes of one complete request (read) and the socket (write, bounded
// by a per-write timeout and a deadline): what httplib's process_request
// reads and writes.
class RequestStream : public httplib::Stream {
 public:
  RequestStream(const Connection& c, std::size_t size, Clock::time_point deadline, Clock::duration write_timeout,
                const std::atomic<Clock::rep>& stop_deadline)
      : c_(c), size_(size), deadline_(deadline), write_timeout_(write_timeout), stop_deadline_(stop_deadline) {}

  bool is_readable() const override { return pos_ < size_; }
  bool is_writable() const override { return WaitWritable(); }

  ssize_t read(char* ptr, size_t size) override {
    const std::size_t n = std::min(size, size_ - pos_);
    std::memcpy(ptr, c_.in.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    // httplib answers Expect: 100-continue once it has the headers; the
    // connection loop did (or the body came anyway): not twice.
    if (!wrote_ && std::string_view(ptr, size) == kContinue) return static_cast<ssize_t>(size);
    wrote_ = true;
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::send(c_.fd, ptr + done, size - done, MSG_NOSIGNAL);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        if (!WaitWritable()) return -1;
      } else {
        return -1;
      }
    }
    return static_cast<ssize_t>(size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { Address(true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { Address(false, ip, port); }
  socket_t socket() const override { return c_.fd; }

 private:
  bool WaitWritable() const {
    const auto now = Clock::now();
    const auto end = std::min({now + write_timeout_, deadline_, Clock::time_point(Clock::duration(stop_deadline_))});
    for (;;) {
      const auto left = std::chrono::duration_cast<milliseconds>(end - Clock::now()).count();
      if (left <= 0) return false;
      pollfd p{c_.fd, POLLOUT, 0};
      const int n = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
      if (n > 0) return (p.revents & POLLOUT) != 0;
      if (n < 0 && errno != EINTR) return false;
      // Stop() may have moved the end nearer: recompute.
      if (n == 0 && Clock::now() >= Clock::time_point(Clock::duration(stop_deadline_))) return false;
    }
  }

  void Address(bool remote, std::string& ip, int& port) const {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    auto* a = reinterpret_cast<sockaddr*>(&addr);
    ip.clear();
    port = 0;
    if ((remote ? ::getpeername(c_.fd, a, &len) : ::getsockname(c_.fd, a, &len)) != 0) return;
    char host[NI_MAXHOST], serv[NI_MAXSERV];
    if (::getnameinfo(a, len, host, sizeof host, serv, sizeof serv, NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
      ip = host;
      port = std::atoi(serv);
    }
  }

  const Connection& c_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool wrote_ = false;
  Clock::time_point deadline_;
  Clock::duration write_timeout_;
  const std::atomic<Clock::rep>& stop_deadline_;
};

// A listening socket on host:port (SO_REUSEADDR, not SO_REUSEPORT: that
// would let a second server bind the same port and take half of the
// connections); -1 when none binds.
int Listen(const std::string& host, int port, int backlog) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0) return -1;
  int fd = -1;
  for (addrinfo* a = found; a != nullptr && fd < 0; a = a->ai_next) {
    fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, a->ai_protocol);
    if (fd < 0) continue;
    int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) != 0 || ::listen(fd, backlog) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  ::freeaddrinfo(found);
  return fd;
}

int BoundPort(int fd) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return 0;
  if (addr.ss_family == AF_INET) return ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
  if (addr.ss_family == AF_INET6) return ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port);
  return 0;
}

}  // namespace

struct HttpServer::Impl {
  ServerOptions options;
  Limits limits;
  Server http;
  int listen_fd = -1;
  int port = 0;
  int wake[2] = {-1, -1};  // Stop() and the workers wake the reader through it

  std::mutex mutex;  // ready, returned, workers_exit
  std::condition_variable work;
  std::deque<std::unique_ptr<Connection>> ready;      // complete requests, for the workers
  std::vector<std::unique_ptr<Connection>> returned;  // kept alive by a worker, back to the reader
  bool workers_exit = false;

  std::atomic<bool> stop{false};
  std::atomic<bool> running{false};
  std::atomic<bool> ran{false};
  std::atomic<Clock::rep> stop_deadline{Clock::time_point::max().time_since_epoch().count()};
  std::atomic<int> live{0};  // open connections, wherever they are
  std::size_t body_budget = 0;            // max_body_buffer_bytes, at least one largest upload
  std::atomic<std::size_t> body_held{0};  // reserved of it

  // Reserves `bytes` of the body budget for `c`'s current request (true
  // when it fits, or nothing is needed).
  bool Reserve(Connection& c, std::size_t bytes) {
    if (bytes == 0 || c.reserved == bytes) return true;
    Release(c);
    std::size_t held = body_held.load();
    do {
      if (held + bytes > body_budget) return false;
    } while (!body_held.compare_exchange_weak(held, held + bytes));
    c.reserved = bytes;
    return true;
  }
  void Release(Connection& c) {
    body_held -= c.reserved;
    c.reserved = 0;
  }
  // Gives back the capacity of c.in that held a body once its reservation
  // is released: else each connection kept open after an upload holds that
  // much memory outside the body budget.
  void Shrink(Connection& c) const {
    if (c.in.capacity() > limits.max_header_bytes + kReadChunk) std::string(c.in).swap(c.in);
  }

  ~Impl() {
    if (listen_fd >= 0) ::close(listen_fd);
    for (int fd : wake)
      if (fd >= 0) ::close(fd);
  }

  // Stop(), from any thread (the reader's too, when its sockets fail): the
  // answers being written get kStopGrace more.
  void RequestStop() {
    if (!stop.exchange(true)) {
      stop_deadline = (Clock::now() + kStopGrace).time_since_epoch().count();
      Wake();
    }
  }

  void Wake() {
    const char b = 1;
    [[maybe_unused]] const ssize_t n = ::write(wake[1], &b, 1);  // full: a wake is pending anyway
  }

  void Close(std::unique_ptr<Connection>& c) {
    Release(*c);
    ::close(c->fd);
    c.reset();
    --live;
    Wake();
  }

  void Dispatch(std::unique_ptr<Connection>& c) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      ready.push_back(std::move(c));
    }
    work.notify_one();
  }

  // Answers `status` with `message` and closes after a short linger (reading
  // and discarding what the client still sends, so that closing with unread
  // bytes does not reset the connection before the client reads the answer).
  void Refuse(Connection& c, int status, const std::string& message, Clock::time_point now) {
    const std::string answer = ErrorAnswer(status, message);
    [[maybe_unused]] const ssize_t n = ::send(c.fd, answer.data(), answer.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    ::shutdown(c.fd, SHUT_WR);
    c.in.clear();
    Release(c);
    Shrink(c);
    c.draining = true;
    c.linger_deadline = now + kLinger;
  }

  // A connection the reader (now) holds: deadlines for its next request.
  void Hold(Connection& c, Clock::time_point now) {
    c.idle_deadline = now + seconds(options.keep_alive_s);
    c.read_deadline = now + seconds(options.read_timeout_s);
    c.request_deadline = now + seconds(options.request_timeout_s);
    c.continue_sent = false;
  }

  // Frames c.in after bytes came (or a worker returned it); false when `c`
  // left the reader (dispatched, or closed).
  bool Frame(std::unique_ptr<Connection>& c, Clock::time_point now) {
    c->in.erase(0, BlankLines(c->in));
    if (c->in.empty()) return true;
    c->frame = FrameRequest(c->in, limits);
    if ((c->frame.state == Framing::kBody || c->frame.state == Framing::kComplete) &&
        !Reserve(*c, c->frame.body_bytes)) {
      Refuse(*c, 503,
             "the server holds other uploads (" + std::to_string(body_budget >> 20) +
                 " MiB in all): retry this one later",
             now);
      return true;
    }
    switch (c->frame.state) {
      case Framing::kComplete:
        Dispatch(c);
        return false;
      case Framing::kRefused:
        Refuse(*c, c->frame.status, c->frame.message, now);
        return true;
      case Framing::kBody:
        // The budget counts the body's bytes: let the buffer hold them (and
        // one read past them) without doubling its capacity as they come.
        c->in.reserve(c->frame.size() + kReadChunk);
        if (c->frame.expect_continue && !c->continue_sent) {
          [[maybe_unused]] const ssize_t n =
              ::send(c->fd, kContinue.data(), kContinue.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
          c->continue_sent = true;
        }
        return true;
      case Framing::kIncomplete:
        return true;
    }
    return true;
  }

  // Whether the bytes of c.in after `old` can change its framing: its body
  // is all there, or (headers incomplete) a line ended or the unfinished
  // line or the headers passed a limit of FrameRequest. Else framing anew
  // gives the same answer: not rescanning the headers after each byte keeps
  // a client that sends them a byte at a time from costing quadratic time.
  bool MayReframe(const Connection& c, std::size_t old) const {
    const Framing& f = c.frame;
    if (f.state == Framing::kBody) return c.in.size() >= f.size();
    if (f.state != Framing::kIncomplete) return true;
    const std::size_t line = std::min(f.line_start, old);
    return c.in.find("\r\n", old > line ? old - 1 : line) != std::string::npos ||
           c.in.size() - line > kMaxRequestLineBytes || c.in.size() > limits.max_header_bytes;
  }

  // Reads what `c` has sent (up to kReadPerWake); false when it left the
  // reader.
  bool Read(std::unique_ptr<Connection>& c, Clock::time_point now) {
    char buf[kReadChunk];
    std::size_t got = 0;
    while (got < kReadPerWake) {
      const ssize_t n = ::recv(c->fd, buf, sizeof buf, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
      if (n <= 0) {  // closed by the client, or an error
        if (!c->draining && !c->in.empty() && n == 0) {
          const std::string answer = ErrorAnswer(400, "the connection closed before the request was complete");
          [[maybe_unused]] const ssize_t k = ::send(c->fd, answer.data(), answer.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
        }
        Close(c);
        return false;
      }
      got += static_cast<std::size_t>(n);
      if (c->draining) continue;
      if (c->in.empty()) c->request_deadline = now + seconds(options.request_timeout_s);
      c->read_deadline = now + seconds(options.read_timeout_s);
      const std::size_t old = c->in.size();
      c->in.append(buf, static_cast<std::size_t>(n));
      if (MayReframe(*c, old)) {
        if (!Frame(c, now)) return false;
        if (c->draining) continue;
      }
    }
    return true;
  }

  // Closes or refuses `c` when a deadline passed; false when it was closed.
  bool CheckDeadlines(std::unique_ptr<Connection>& c, Clock::time_point now) {
    if (c->draining) {
      if (now < c->linger_deadline) return true;
    } else if (c->in.empty()) {
      if (now < c->idle_deadline) return true;
    } else {
      if (now >= c->request_deadline) {
        Refuse(*c, 408,
               "the request was not complete within " + std::to_string(options.request_timeout_s) +
                   " s of its first byte (the server's request deadline)",
               now);
      } else if (now >= c->read_deadline) {
        Refuse(*c, 408, "no byte of the request came for " + std::to_string(options.read_timeout_s) + " s", now);
      }
      return true;
    }
    Close(c);
    return false;
  }

  Clock::time_point NextDeadline(const Connection& c) const {
    if (c.draining) return c.linger_deadline;
    if (c.in.empty()) return c.idle_deadline;
    return std::min(c.read_deadline, c.request_deadline);
  }

  void Accept(std::vector<std::unique_ptr<Connection>>& conns, Clock::time_point now,
              Clock::time_point* resume) {
    while (live < options.max_connections) {
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        if (errno == EINTR || errno == ECONNABORTED) continue;
        // Out of descriptors or memory: the listening socket stays readable,
        // so wait a little instead of spinning.
        if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) *resume = now + milliseconds(100);
        return;
      }
      int yes = 1;
      // Headers and body go out in separate writes: without TCP_NODELAY,
      // Nagle and the client's delayed ACK hold the body back ~40 ms.
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
      auto c = std::make_unique<Connection>();
      c->fd = fd;
      Hold(*c, now);
      ++live;
      conns.push_back(std::move(c));
    }
  }

  // Stop(): accept what the kernel queued, read what every connection has
  // sent, answer the complete requests; close the rest now.
  void BeginStop(std::vector<std::unique_ptr<Connection>>& conns) {
    const auto now = Clock::now();
    if (listen_fd >= 0) {
      Clock::time_point ignored;
      Accept(conns, now, &ignored);
      ::close(listen_fd);
      listen_fd = -1;
    }
    for (auto& c : conns) Settle(c, now);
  }

  // While stopping: a connection the reader holds is answered when its
  // request is complete, else closed.
  void Settle(std::unique_ptr<Connection>& c, Clock::time_point now) {
    if (!c->draining) Read(c, now);  // dispatches a request that is complete now
    if (c) Close(c);
  }

  bool ReaderLoop() {
    std::vector<std::unique_ptr<Connection>> conns;
    std::vector<pollfd> fds;
    bool stopping = false, ok = true;
    Clock::time_point accept_resume{};
    for (;;) {
      if (!stopping && stop) {
        stopping = true;
        BeginStop(conns);
      }
      auto now = Clock::now();
      {
        std::vector<std::unique_ptr<Connection>> back;
        {
          std::lock_guard<std::mutex> lock(mutex);
          back.swap(returned);
        }
        for (auto& c : back) {
          // Its bytes (a pipelined request's beginning, if any) are framed
          // anew; a worker keeps a connection while a complete one is there.
          Hold(*c, now);
          c->frame = {};
          if (!Frame(c, now)) continue;  // dispatched, or closed
          if (stopping) {
            Settle(c, now);
          } else {
            conns.push_back(std::move(c));
          }
        }
      }
      conns.erase(std::remove(conns.begin(), conns.end(), nullptr), conns.end());
      if (stopping && live == 0) break;
      for (auto& c : conns) CheckDeadlines(c, now);
      conns.erase(std::remove(conns.begin(), conns.end(), nullptr), conns.end());

      fds.clear();
      fds.push_back({wake[0], POLLIN, 0});
      const bool accepting = !stopping && live < options.max_connections && now >= accept_resume;
      if (accepting) fds.push_back({listen_fd, POLLIN, 0});
      const std::size_t first = fds.size(), polled = conns.size();
      Clock::time_point next = now + seconds(1);
      if (!accepting && !stopping && live < options.max_connections) next = std::min(next, accept_resume);
      for (const auto& c : conns) {
        fds.push_back({c->fd, POLLIN, 0});
        next = std::min(next, NextDeadline(*c));
      }
      const auto wait = std::chrono::duration_cast<milliseconds>(next - now).count() + 1;
      const int n = ::poll(fds.data(), fds.size(), static_cast<int>(std::max<long long>(wait, 0)));
      if (n < 0) {
        if (errno == EINTR) continue;
        ok = false;  // cannot wait on our sockets: stop
        RequestStop();
        continue;
      }
      now = Clock::now();
      if (fds[0].revents) {
        char buf[256];
        while (::read(wake[0], buf, sizeof buf) > 0) {
        }
      }
      if (accepting && fds[1].revents) {
        if (fds[1].revents & (POLLERR | POLLNVAL)) {
          ok = false;
          RequestStop();
        } else {
          Accept(conns, now, &accept_resume);
        }
      }
      for (std::size_t i = 0; i < polled; ++i)
        if (fds[first + i].revents) Read(conns[i], now);
      conns.erase(std::remove(conns.begin(), conns.end(), nullptr), conns.end());
    }
    return ok;
  }

  // Answers a connection's complete requests (pipelined ones too, in
  // order); true when it stays open (back to the reader).
  bool Serve(Connection& c) {
    for (;;) {
      const std::size_t size = c.frame.size();
      ++c.requests;
      const std::size_t blank = BlankLines(std::string_view(c.in).substr(size));
      const Framing next = FrameRequest(std::string_view(c.in).substr(size + blank), limits);
      const bool more = next.state == Framing::kComplete;
      const bool close = c.requests >= kKeepAliveMaxCount || (stop && !more);
      RequestStream strm(c, size, Clock::now() + seconds(options.request_timeout_s), seconds(options.read_timeout_s),
                         stop_deadline);
      bool closed = false;
      const bool ok = http.Process(strm, close, closed);
      c.in.erase(0, size + blank);
      Release(c);
      Shrink(c);
      if (!ok || closed || close) return false;
      if (!more || !Reserve(c, next.body_bytes)) return true;  // the reader frames (or refuses) the rest
      c.frame = next;
    }
  }

  void WorkerLoop() {
    for (;;) {
      std::unique_ptr<Connection> c;
      {
        std::unique_lock<std::mutex> lock(mutex);
        work.wait(lock, [&] { return !ready.empty() || workers_exit; });
        if (ready.empty()) return;
        c = std::move(ready.front());
        ready.pop_front();
      }
      if (Serve(*c)) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          returned.push_back(std::move(c));
        }
        Wake();
      } else {
        Close(c);
      }
    }
  }
};

HttpServer::HttpServer(const ViewerApi& api, const ServerOptions& options) : impl_(std::make_unique<Impl>()) {
  RequireValid(options, "serve");
  Impl& m = *impl_;
  m.options = options;
  httplib::Server& s = m.http;
  // (The Host header is checked by FrameRequest, before a request gets here.)
  auto handle = [&api](const httplib::Request& req, httplib::Response& res) {
    std::map<std::string, std::string> params;
    for (const auto& [k, v] : req.params) params.emplace(k, v);  // the first value of each
    ApiResponse r = api.Handle(req.method, req.path, params, req.body);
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
  m.limits.max_header_bytes = options.max_header_bytes;
  m.limits.max_header_lines = options.max_header_lines;
  m.limits.max_body_bytes = api.options().max_upload_bytes;
  m.limits.loopback_only = IsLoopbackHost(options.host);
  m.body_budget = std::max(options.max_body_buffer_bytes, api.options().max_upload_bytes);
  m.limits.too_large = "POST an image's bytes (Content-Type application/octet-stream or image/*, not a form) of "
                       "at most " + std::to_string(api.options().max_upload_bytes) + " bytes";
  // httplib's own refusals (bad request line, too large): a JSON body too.
  const std::string too_large = "request too large: " + m.limits.too_large;
  s.set_error_handler([too_large](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string why = res.status == 413   ? too_large
                            : res.status == 414 ? "URI too long"
                                                : "malformed request (expected METHOD /path HTTP/1.1, then headers)";
    res.set_content(ErrorResponse(res.status, why).body, "application/json");
  });
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    res.status = 500;
    res.set_content(ErrorResponse(500, "internal error").body, "application/json");
  });
  s.set_payload_max_length(api.options().max_upload_bytes);
  // The Keep-Alive header httplib writes: our values.
  s.set_keep_alive_timeout(options.keep_alive_s);
  s.set_keep_alive_max_count(kKeepAliveMaxCount);

  Require(::pipe2(m.wake, O_CLOEXEC | O_NONBLOCK) == 0, "serve: cannot make a pipe");
  m.listen_fd = Listen(options.host, options.port, options.listen_backlog);
  if (options.port == 0) {
    Require(m.listen_fd >= 0, "serve: cannot bind " + options.host + " (any port)");
  } else {
    Require(m.listen_fd >= 0, "serve: cannot bind " + options.host + ":" + std::to_string(options.port) +
                                  " (in use, or not an address of this machine?)");
  }
  m.port = BoundPort(m.listen_fd);
}

HttpServer::~HttpServer() { Stop(); }

int HttpServer::port() const { return impl_->port; }

bool HttpServer::Run() {
  Impl& m = *impl_;
  if (m.ran.exchange(true)) return false;
  m.running = true;
  std::vector<std::thread> workers;
  for (int i = 0; i < m.options.threads; ++i) workers.emplace_back([&m] { m.WorkerLoop(); });
  const bool ok = m.ReaderLoop();
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.workers_exit = true;
  }
  m.work.notify_all();
  for (auto& t : workers) t.join();
  m.running = false;
  return ok;
}

void HttpServer::Stop() { impl_->RequestStop(); }

bool HttpServer::IsRunning() const { return impl_->running; }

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
  std::thread waiter([&] {
    unsigned char b = 0;
    ssize_t n;
    while ((n = ::read(g_signal_pipe[0], &b, 1)) < 0 && errno == EINTR) {
    }
    if (n == 1 && b != 0) {
      got = b;
      server.Stop();  // before Run() serves too: Run() then returns at once
    }
  });
  if (on_ready) on_ready();
  server.Run();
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
