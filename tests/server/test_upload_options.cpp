// The edge parsers: options, media types, callback URLs, configuration.
#include "config.h"
#include "jobs/webhook.h"
#include "upload.h"
#include "util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

namespace nonobtuse::server {
namespace {

JobSpec from_query(std::multimap<std::string, std::string> q) {
  return parse_job_options(q);
}

TEST(JobOptions, QueryAndJsonGiveTheSameOptions) {
  const JobSpec a = from_query({{"min_angle_deg", "25"},
                                {"draco", "true"},
                                {"draco_bits", "12"},
                                {"target_faces", "500"},
                                {"format", "gltf"}});
  const JobSpec b = parse_job_options_json(
      R"({"min_angle_deg": 25, "draco": true, "draco_bits": 12, "target_faces": 500, "format": "gltf"})");
  for (const JobSpec* s : {&a, &b}) {
    EXPECT_EQ(s->options.remesh.angles.min_angle_deg, 25);
    EXPECT_EQ(s->options.remesh.target_faces, 500u);
    EXPECT_TRUE(s->options.write.draco);
    EXPECT_EQ(s->options.write.draco_position_bits, 12);
    EXPECT_EQ(s->options.write.format, MeshFormat::kGltf);
  }
}

TEST(JobOptions, BadOptionsAre400InvalidOptions) {
  const std::vector<std::multimap<std::string, std::string>> bad = {
      {{"nope", "1"}},
      {{"min_angle_deg", "61"}},
      {{"min_angle_deg", "1e999"}},
      {{"method", "magic"}},
      {{"draco_bits", "0"}},
      {{"target_faces", "-3"}},
      {{"seed", "1"}},  // no method is randomised: not an option
      {{"keep_size", "yes"}},
      {{"target_faces", "1"}, {"target_edge_length", "1"}},
      {{"format", "stl"}},
      {{"draco", "1"}, {"draco", "0"}},
  };
  for (const auto& q : bad) {
    try {
      from_query(q);
      ADD_FAILURE() << q.begin()->first << " was accepted";
    } catch (const ApiError& e) {
      EXPECT_EQ(e.status, 400);
      EXPECT_EQ(e.code, "invalid_options");
    }
  }
  for (const char* j :
       {"[]", "{", "73380E06503E6EE.E12}", R"({"target_faces": 1e999})", R"({"draco": "true"})",
        R"({"target_faces": 1.5})", R"({"target_faces": -1})"}) {
    EXPECT_THROW(parse_job_options_json(j), ApiError) << j;
  }
}

TEST(UploadFormat, MediaTypeThenFileNameThenMagic) {
  EXPECT_EQ(upload_format("model/gltf-binary", "", "xx"), MeshFormat::kGlb);
  EXPECT_EQ(upload_format("Model/GLTF+JSON; charset=utf-8", "", "xx"), MeshFormat::kGltf);
  EXPECT_EQ(upload_format("application/x-draco", "", "xx"), MeshFormat::kDraco);
  EXPECT_EQ(upload_format("application/octet-stream", "a.DRC", "xx"), MeshFormat::kDraco);
  EXPECT_EQ(upload_format("", "", "glTF\x02\0\0\0"), MeshFormat::kGlb);
  EXPECT_EQ(upload_format("", "", "  {\"asset\":{}}"), MeshFormat::kGltf);
  EXPECT_EQ(upload_format("", "", "DRACO\x02\x02"), MeshFormat::kDraco);
  try {
    upload_format("image/png", "", "x");
    ADD_FAILURE();
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status, 415);
    EXPECT_EQ(e.code, "unsupported_media_type");
  }
  try {
    upload_format("", "", "v 0 0 0\nf 1 2 3\n");
    ADD_FAILURE();
  } catch (const ApiError& e) {
    EXPECT_EQ(e.code, "unknown_format");
  }
}

TEST(CallbackUrl, ParsesAndChecksTheAllowList) {
  const auto u = parse_callback_url("HTTP://Hooks.Example:8443/a/b?c=d");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->scheme, "http");
  EXPECT_EQ(u->host, "hooks.example");
  EXPECT_EQ(u->port, 8443);
  EXPECT_EQ(u->path, "/a/b?c=d");
  EXPECT_TRUE(callback_allowed(*u, {"hooks.example"}));
  EXPECT_TRUE(callback_allowed(*u, {"HOOKS.example:8443"}));
  EXPECT_FALSE(callback_allowed(*u, {"hooks.example:80"}));
  EXPECT_FALSE(callback_allowed(*u, {}));
  const auto v6 = parse_callback_url("https://[::1]/x");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->port, 443);
  EXPECT_TRUE(callback_allowed(*v6, {"[::1]"}));
  for (const char* bad : {"ftp://x/", "http://", "http://a@b/", "http://x:0/", "http://x:99999/",
                          "http://x/#f", "//x/", "http://x /", "javascript:alert(1)"}) {
    EXPECT_FALSE(parse_callback_url(bad)) << bad;
  }
}

TEST(Config, FlagsWinOverEnvironmentWhichWinsOverDefaults) {
  const char* argv[] = {"nonobtuse-server", "--port", "9000", "--max-upload-bytes=1000",
                        "--enable-test-hooks"};
  const auto parsed = load_config(5, argv,
                                  {{"NONOBTUSE_PORT", "7000"},
                                   {"NONOBTUSE_QUEUE_SIZE", "3"},
                                   {"NONOBTUSE_CORS_ORIGINS", " a.example, b.example "}});
  EXPECT_EQ(parsed.config.port, 9000);
  EXPECT_EQ(parsed.config.queue_size, 3);
  EXPECT_EQ(parsed.config.max_upload_bytes, 1000u);
  EXPECT_TRUE(parsed.config.enable_test_hooks);
  EXPECT_EQ(parsed.config.cors_origins, (std::vector<std::string>{"a.example", "b.example"}));
  EXPECT_GE(parsed.config.workers, 1) << "0 means one per core";
  const char* bad[] = {"nonobtuse-server", "--port", "70000"};
  EXPECT_THROW(load_config(3, bad, {}), ConfigError);
  const char* unknown[] = {"nonobtuse-server", "--colour", "red"};
  EXPECT_THROW(load_config(3, unknown, {}), ConfigError);
  EXPECT_THROW(load_config(1, argv, {{"NONOBTUSE_WORKERS", "many"}}), ConfigError);
  EXPECT_NE(help_text().find("NONOBTUSE_MAX_UPLOAD_BYTES"), std::string::npos);
}

TEST(Config, WorkersTimesThreadsPerJobStayWithinTheCoresByDefault) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const char* one[] = {"nonobtuse-server", "--workers", "1"};
  EXPECT_EQ(load_config(3, one, {}).config.threads_per_job, cores);
  const auto by_default = load_config(1, one, {}).config;
  EXPECT_EQ(by_default.workers, cores);
  EXPECT_EQ(by_default.threads_per_job, 1);
  const char* many[] = {"nonobtuse-server", "--workers", "64"};
  EXPECT_EQ(load_config(3, many, {}).config.threads_per_job, 1) << "never below one";
  const auto given = load_config(1, one, {{"NONOBTUSE_THREADS_PER_JOB", "3"}}).config;
  EXPECT_EQ(given.threads_per_job, 3);
  const char* bad[] = {"nonobtuse-server", "--threads-per-job", "-1"};
  EXPECT_THROW(load_config(3, bad, {}), ConfigError);
}

TEST(Ids, AreRandom128BitHex) {
  const std::string a = random_id(), b = random_id();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_NE(a, b);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  Sha256 h;
  h.update("abc");
  EXPECT_EQ(h.hex_digest(), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(iso8601(WallClock::time_point{} + std::chrono::milliseconds(1'700'000'000'123)),
            "2023-11-14T22:13:20.123Z");
}

}  // namespace
}  // namespace nonobtuse::server
