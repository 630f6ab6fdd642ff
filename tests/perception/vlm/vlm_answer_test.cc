#include "perception/vlm/vlm_answer.h"

#include <doctest/doctest.h>

#include "perception/vlm/sha256.h"
#include "perception/vlm/vlm_request.h"

namespace rover::perception {
namespace {

TerrainAssessment Assessment(const ClassifierResult& r) {
  REQUIRE_MESSAGE(Ok(r), (Ok(r) ? "" : std::get<ClassifierError>(r).reason));
  return std::get<TerrainAssessment>(r);
}

ClassifierError Failure(const ClassifierResult& r) {
  REQUIRE_FALSE(Ok(r));
  return std::get<ClassifierError>(r);
}

TEST_CASE("A plain JSON answer parses into every field of the assessment") {
  const auto r = ParseAssessmentContent(
      R"({"terrain": "rocky", "rock_complexity": 0.66, "slope_complexity": 0.18,
          "rationale": "scattered boulders on gentle ground"})",
      "vlm:test");
  const auto a = Assessment(r);
  CHECK(a.terrain == nav::TerrainClass::kRocky);
  CHECK(a.rock_complexity == doctest::Approx(0.66).epsilon(1e-12));
  CHECK(a.slope_complexity == doctest::Approx(0.18).epsilon(1e-12));
  CHECK(a.rationale == "scattered boulders on gentle ground");
  CHECK(a.source == "vlm:test");
}

TEST_CASE("A json fence around the object is tolerated, other fences are not") {
  const std::string body =
      R"({"terrain": "challenging", "rock_complexity": 0.4, "slope_complexity": 0.7, "rationale": ""})";
  CHECK(Assessment(ParseAssessmentContent("```json\n" + body + "\n```", "s")).terrain ==
        nav::TerrainClass::kChallenging);
  CHECK(Assessment(ParseAssessmentContent("  ```\n" + body + "\n```  \n", "s")).terrain ==
        nav::TerrainClass::kChallenging);
  CHECK(Failure(ParseAssessmentContent("```python\n" + body + "\n```", "s")).status ==
        ClassifierStatus::kBadAnswer);
  CHECK(Failure(ParseAssessmentContent("```json\n" + body, "s")).reason.find("unterminated") !=
        std::string::npos);
}

TEST_CASE("Wrong class names, missing fields and out-of-range scores are errors, not guesses") {
  struct Case {
    const char* content;
    const char* reason_part;
  };
  const Case cases[] = {
      {R"({"terrain": "sandy", "rock_complexity": 0.1, "slope_complexity": 0.1})", "sandy"},
      {R"({"terrain": "Rocky", "rock_complexity": 0.1, "slope_complexity": 0.1})", "Rocky"},
      {R"({"terrain": 2, "rock_complexity": 0.1, "slope_complexity": 0.1})", "terrain"},
      {R"({"rock_complexity": 0.1, "slope_complexity": 0.1})", "missing field \"terrain\""},
      {R"({"terrain": "flat", "slope_complexity": 0.1})", "missing field \"rock_complexity\""},
      {R"({"terrain": "flat", "rock_complexity": 0.1})", "missing field \"slope_complexity\""},
      {R"({"terrain": "flat", "rock_complexity": 1.7, "slope_complexity": 0.1})", "[0, 1]"},
      {R"({"terrain": "flat", "rock_complexity": 0.1, "slope_complexity": -0.01})", "[0, 1]"},
      {R"({"terrain": "flat", "rock_complexity": "low", "slope_complexity": 0.1})", "number"},
      {R"({"terrain": "flat", "rock_complexity": 0.1, "slope_complexity": 0.1, "rationale": 3})",
       "rationale"},
      {R"(["flat", 0.1, 0.1])", "not an object"},
      {R"(The terrain looks flat.)", "not JSON"},
      {R"()", "empty"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.content);
    const auto e = Failure(ParseAssessmentContent(c.content, "s"));
    CHECK(e.status == ClassifierStatus::kBadAnswer);
    CHECK_MESSAGE(e.reason.find(c.reason_part) != std::string::npos, e.reason);
  }
}

TEST_CASE("A model that declines is reported as a refusal") {
  CHECK(Failure(ParseAssessmentContent("I'm sorry, but I can't help with that.", "s")).status ==
        ClassifierStatus::kRefused);
  const auto refused = ExtractMessageContent(
      R"({"choices":[{"message":{"role":"assistant","content":null,"refusal":"I cannot do that."},"finish_reason":"stop"}]})");
  REQUIRE(std::holds_alternative<ClassifierError>(refused));
  CHECK(std::get<ClassifierError>(refused).status == ClassifierStatus::kRefused);
  const auto filtered = ExtractMessageContent(
      R"({"choices":[{"message":{"role":"assistant","content":""},"finish_reason":"content_filter"}]})");
  REQUIRE(std::holds_alternative<ClassifierError>(filtered));
  CHECK(std::get<ClassifierError>(filtered).status == ClassifierStatus::kRefused);
}

TEST_CASE("The message content comes out of a chat completion as a string or as text parts") {
  const auto plain = ExtractMessageContent(
      R"({"id":"x","choices":[{"index":0,"message":{"role":"assistant","content":"hello"}}]})");
  REQUIRE(std::holds_alternative<std::string>(plain));
  CHECK(std::get<std::string>(plain) == "hello");
  const auto parts = ExtractMessageContent(
      R"({"choices":[{"message":{"content":[{"type":"text","text":"a"},{"type":"text","text":"b"}]}}]})");
  REQUIRE(std::holds_alternative<std::string>(parts));
  CHECK(std::get<std::string>(parts) == "ab");
  for (const char* bad : {"{", "[]", R"({"choices":[]})", R"({"choices":[{"x":1}]})"}) {
    CAPTURE(bad);
    const auto r = ExtractMessageContent(bad);
    REQUIRE(std::holds_alternative<ClassifierError>(r));
    CHECK(std::get<ClassifierError>(r).status == ClassifierStatus::kBadAnswer);
  }
}

TEST_CASE("SHA-256 matches the FIPS 180-4 test vectors") {
  Sha256 empty;
  CHECK(empty.FinishHex() == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  Sha256 abc;
  abc.Update("abc");
  CHECK(abc.FinishHex() == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  Sha256 two_blocks;
  two_blocks.Update("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq");
  CHECK(two_blocks.FinishHex() ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // a million 'a' fed in uneven pieces
  Sha256 million;
  const std::string chunk(997, 'a');
  std::size_t left = 1000000;
  while (left > 0) {
    const std::size_t n = std::min(left, chunk.size());
    million.Update(chunk.data(), n);
    left -= n;
  }
  CHECK(million.FinishHex() == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("Base64 matches the RFC 4648 test vectors") {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) {
    const std::string s(in);
    CHECK(Base64Encode(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()) == out);
  }
}

}  // namespace
}  // namespace rover::perception
