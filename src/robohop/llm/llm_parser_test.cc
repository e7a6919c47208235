#include "robohop/llm/llm_parser.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "robohop/core/error.h"

namespace robohop {
namespace {

using Fallback = std::function<std::optional<LlmRelationalParse>(const std::string&)>;

std::string ChatReply(const std::string& content) {
  nlohmann::json j = {{"choices", {{{"message", {{"role", "assistant"}, {"content", content}}}}}}};
  return j.dump();
}

// An httplib server on 127.0.0.1:<free port> answering POST /v1/chat/completions
// with `handler`, run in a background thread; stopped and joined on destruction.
class FakeLlmServer {
 public:
  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;
  explicit FakeLlmServer(Handler handler) : handler_(std::move(handler)) {
    server_.Post("/v1/chat/completions", [this](const httplib::Request& req, httplib::Response& res) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        last_body_ = req.body;
        has_auth_ = req.has_header("Authorization");
        auth_ = req.get_header_value("Authorization");
        ++requests_;
      }
      handler_(req, res);
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    EXPECT_GT(port_, 0);
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    for (int i = 0; i < 200 && !server_.is_running(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ~FakeLlmServer() {
    server_.stop();
    if (thread_.joinable()) thread_.join();
  }
  std::string BaseUrl() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::string last_body() {
    std::lock_guard<std::mutex> lock(mu_);
    return last_body_;
  }
  bool has_auth() {
    std::lock_guard<std::mutex> lock(mu_);
    return has_auth_;
  }
  std::string auth() {
    std::lock_guard<std::mutex> lock(mu_);
    return auth_;
  }
  int requests() {
    std::lock_guard<std::mutex> lock(mu_);
    return requests_;
  }

 private:
  Handler handler_;
  httplib::Server server_;
  std::thread thread_;
  int port_ = -1;
  std::mutex mu_;
  std::string last_body_, auth_;
  bool has_auth_ = false;
  int requests_ = 0;
};

FakeLlmServer::Handler Reply(const std::string& content) {
  return [content](const httplib::Request&, httplib::Response& res) {
    res.set_content(ChatReply(content), "application/json");
  };
}

LlmOptions Options(const std::string& url, double timeout_s = 5) {
  LlmOptions o;
  o.url = url;
  o.timeout_s = timeout_s;
  o.api_key_env = "ROBOHOP_LLM_API_KEY";
  return o;
}

// Parses and expects an Error whose message contains `needle`.
void ExpectParseError(const LlmRelationalParser& parser, const std::string& needle) {
  try {
    parser.Parse("the closest seat to the coffee shop");
    ADD_FAILURE() << "expected robohop::Error containing '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

const Fallback kBuiltIn = [](const std::string&) -> std::optional<LlmRelationalParse> {
  return LlmRelationalParse{"seat", "coffee shop"};
};

void ExpectFallbackUsed(const LlmRelationalParser& parser) {
  std::string warning;
  const LlmRelationalParse p = ParseWithFallback(parser, "the closest seat to the coffee shop",
                                                 kBuiltIn, &warning);
  EXPECT_EQ(p.target, "seat");
  EXPECT_EQ(p.reference, "coffee shop");
  EXPECT_NE(warning.find("LLM parse failed ("), std::string::npos) << warning;
  EXPECT_NE(warning.find("used the built-in parser"), std::string::npos) << warning;
}

// A port nothing listens on: bound to an ephemeral port, then closed.
int ClosedPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  socklen_t len = sizeof(addr);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

TEST(LlmParserTest, GoodReplyAndRequestBodyWithoutKey) {
  ::unsetenv("ROBOHOP_LLM_API_KEY");
  FakeLlmServer server(Reply(R"({"target": "  Seat ", "reference": "Coffee Shop"})"));
  LlmRelationalParser parser(Options(server.BaseUrl()));
  const LlmRelationalParse p = parser.Parse("the closest seat to the coffee shop");
  EXPECT_EQ(p.target, "seat");
  EXPECT_EQ(p.reference, "coffee shop");

  const nlohmann::json body = nlohmann::json::parse(server.last_body());
  EXPECT_EQ(body["model"], "gpt-4o-mini");
  EXPECT_EQ(body["temperature"], 0);
  EXPECT_EQ(body["response_format"]["type"], "json_object");
  ASSERT_EQ(body["messages"].size(), 2u);
  EXPECT_EQ(body["messages"][0]["role"], "system");
  EXPECT_NE(body["messages"][0]["content"].get<std::string>().find("\"reference\""),
            std::string::npos);
  EXPECT_EQ(body["messages"][1]["role"], "user");
  EXPECT_EQ(body["messages"][1]["content"], "the closest seat to the coffee shop");
  EXPECT_FALSE(server.has_auth());
}

TEST(LlmParserTest, SendsBearerKeyWhenEnvSet) {
  ::setenv("ROBOHOP_LLM_API_KEY", "sk-test-123", 1);
  FakeLlmServer server(Reply(R"({"target": "seat", "reference": "coffee shop"})"));
  LlmOptions o = Options(server.BaseUrl() + "/chat/completions");  // full endpoint form
  o.model = "my-model";
  LlmRelationalParser parser(o);
  parser.Parse("the closest seat to the coffee shop");
  ::unsetenv("ROBOHOP_LLM_API_KEY");
  EXPECT_TRUE(server.has_auth());
  EXPECT_EQ(server.auth(), "Bearer sk-test-123");
  EXPECT_EQ(nlohmann::json::parse(server.last_body())["model"], "my-model");
}

TEST(LlmParserTest, FencedReplyAndProse) {
  ::unsetenv("ROBOHOP_LLM_API_KEY");
  FakeLlmServer server(Reply(
      "Sure! Here it is:\n```json\n{\"target\": \"chair {cushioned}\", \"reference\": "
      "\"Coffee shop counter\"}\n```\nHope that helps."));
  LlmRelationalParser parser(Options(server.BaseUrl()));
  const LlmRelationalParse p = parser.Parse("the closest chair to the coffee shop");
  EXPECT_EQ(p.target, "chair {cushioned}");
  EXPECT_EQ(p.reference, "coffee shop counter");

  std::string warning = "stale";
  ParseWithFallback(parser, "the closest chair to the coffee shop", kBuiltIn, &warning);
  EXPECT_TRUE(warning.empty()) << warning;
}

TEST(LlmParserTest, MissingReferenceIsError) {
  FakeLlmServer server(Reply(R"({"target": "seat"})"));
  LlmRelationalParser parser(Options(server.BaseUrl()));
  ExpectParseError(parser, "\"reference\"");
  ExpectFallbackUsed(parser);
}

TEST(LlmParserTest, BadFieldsAreErrors) {
  EXPECT_THROW(ParseRelationalContent(R"({"target": "", "reference": "x"})"), Error);
  EXPECT_THROW(ParseRelationalContent(R"({"target": 3, "reference": "x"})"), Error);
  EXPECT_THROW(ParseRelationalContent(R"({"target": ")" + std::string(201, 'a') +
                                      R"(", "reference": "x"})"),
               Error);
  EXPECT_EQ(ParseRelationalContent(R"({"target": ")" + std::string(200, 'A') +
                                   R"(", "reference": "x"})")
                .target,
            std::string(200, 'a'));
}

TEST(LlmParserTest, NonJsonContentIsError) {
  FakeLlmServer server(Reply("The target is a seat and the reference is a coffee shop."));
  LlmRelationalParser parser(Options(server.BaseUrl()));
  ExpectParseError(parser, "no JSON object");
  ExpectFallbackUsed(parser);
}

TEST(LlmParserTest, NonJsonBodyIsError) {
  FakeLlmServer server([](const httplib::Request&, httplib::Response& res) {
    res.set_content("<html>gateway</html>", "text/html");
  });
  LlmRelationalParser parser(Options(server.BaseUrl()));
  ExpectParseError(parser, "not JSON");
}

TEST(LlmParserTest, HttpErrorStatusIsError) {
  FakeLlmServer server([](const httplib::Request&, httplib::Response& res) {
    res.status = 500;
    res.set_content(R"({"error": "boom"})", "application/json");
  });
  LlmRelationalParser parser(Options(server.BaseUrl()));
  ExpectParseError(parser, "HTTP status 500");
  ExpectFallbackUsed(parser);
}

TEST(LlmParserTest, SlowServerTimesOut) {
  // The server answers only when the test lets it (after 60 s at the
  // latest): the parser can only return "timed out" before that through its
  // own 0.3 s timeout; without one it would get the answer and parse it.
  std::mutex mu;
  std::condition_variable cv;
  bool release = false, answered = false;
  FakeLlmServer server([&](const httplib::Request&, httplib::Response& res) {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait_for(lock, std::chrono::seconds(60), [&] { return release; });
    answered = true;
    res.set_content(ChatReply(R"({"target": "seat", "reference": "coffee shop"})"),
                    "application/json");
  });
  LlmRelationalParser parser(Options(server.BaseUrl(), 0.3));
  ExpectParseError(parser, "timed out");
  {
    std::lock_guard<std::mutex> lock(mu);
    EXPECT_FALSE(answered) << "the parser waited for the server's answer";
    release = true;
  }
  cv.notify_all();
}

TEST(LlmParserTest, ClosedPortIsError) {
  LlmRelationalParser parser(
      Options("http://127.0.0.1:" + std::to_string(ClosedPort()) + "/v1", 1));
  ExpectParseError(parser, "request failed");
  ExpectFallbackUsed(parser);
}

TEST(LlmParserTest, FallbackGivingNothingThrows) {
  LlmRelationalParser parser(
      Options("http://127.0.0.1:" + std::to_string(ClosedPort()) + "/v1", 1));
  std::string warning;
  const Fallback none = [](const std::string&) { return std::optional<LlmRelationalParse>(); };
  EXPECT_THROW(ParseWithFallback(parser, "go somewhere", none, &warning), Error);
  EXPECT_THROW(ParseWithFallback(parser, "go somewhere", Fallback(), &warning), Error);
}

TEST(LlmParserTest, InvalidOptionsNamed) {
  std::string error;
  LlmOptions o;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("url"), std::string::npos) << error;

  o.url = "ftp://example.com/v1";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("url"), std::string::npos) << error;
  EXPECT_NE(error.find("scheme"), std::string::npos) << error;

  o.url = "127.0.0.1:8080/v1";
  EXPECT_FALSE(o.IsValid(&error));
  o.url = "http://:8080/v1";
  EXPECT_FALSE(o.IsValid(&error));
  o.url = "http://127.0.0.1:99999/v1";
  EXPECT_FALSE(o.IsValid(&error));

  o.url = "http://127.0.0.1:8080/v1";
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.timeout_s = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("timeout_s"), std::string::npos) << error;
  o.timeout_s = -1;
  EXPECT_FALSE(o.IsValid(&error));
  o.timeout_s = 1;
  o.model = " ";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("model"), std::string::npos) << error;

  EXPECT_THROW(LlmRelationalParser(LlmOptions{}), Error);
  LlmOptions bad;
  bad.url = "gopher://x";
  EXPECT_THROW(LlmRelationalParser{bad}, Error);
}

TEST(LlmParserTest, EndpointForms) {
  LlmOptions o;
  o.url = "http://127.0.0.1:8080/v1/";
  EXPECT_EQ(LlmRelationalParser(o).Endpoint(), "http://127.0.0.1:8080/v1/chat/completions");
  o.url = "http://localhost:9/v1/chat/completions";
  EXPECT_EQ(LlmRelationalParser(o).Endpoint(), "http://localhost:9/v1/chat/completions");
  o.url = "http://localhost";
  EXPECT_EQ(LlmRelationalParser(o).Endpoint(), "http://localhost:80/chat/completions");
}

}  // namespace
}  // namespace robohop
