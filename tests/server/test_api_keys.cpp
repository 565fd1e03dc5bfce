// The key file format (ids, roles, the errors it names), the key ring's
// authentication and reloads, who may see a job, and the per-key label budget.
#include "api_keys.h"
#include "jobs/job.h"
#include "jobs/job_store.h"
#include "metrics.h"
#include "util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace nonobtuse::server {
namespace {

std::string default_id(const std::string& key) {
  Sha256 d;
  d.update(key);
  return "key-" + d.hex_digest().substr(0, 12);
}

std::string error_of(const std::string& text) {
  try {
    parse_api_keys(text, "keys");
  } catch (const KeyFileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ApiKeys, PlainLinesAreKeysWithADigestIdAndTheClientRole) {
  const auto keys = parse_api_keys("# comment\n\n  alpha  \r\n\tbeta\n", "keys");
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_EQ(keys[0].id, default_id("alpha"));
  EXPECT_EQ(keys[1].id, default_id("beta"));
  EXPECT_EQ(keys[0].role, KeyRole::kClient);
  EXPECT_EQ(keys[0].id.size(), 16u);
  for (const ApiKey& k : keys) {
    EXPECT_EQ(k.digest.size(), 64u);
    EXPECT_EQ(k.digest.find("alpha"), std::string::npos);
  }
}

TEST(ApiKeys, IdsAndRolesFollowTheKey) {
  const auto keys = parse_api_keys(
      "a1 id=team-a\na2 id=team-a\nops role=operator id=ops\nprom role=metrics\n", "keys");
  ASSERT_EQ(keys.size(), 4u);
  EXPECT_EQ(keys[0].id, "team-a");
  EXPECT_EQ(keys[1].id, "team-a") << "two keys may share an id (a rotation)";
  EXPECT_EQ(keys[2].id, "ops");
  EXPECT_EQ(keys[2].role, KeyRole::kOperator);
  EXPECT_EQ(keys[3].role, KeyRole::kMetrics);
  EXPECT_EQ(keys[3].id, default_id("prom"));
}

TEST(ApiKeys, BadFilesNameTheLineAndNeverTheKey) {
  EXPECT_EQ(error_of("# only a comment\n\n"), "keys holds no key");
  EXPECT_EQ(error_of("a\nb\na\n"), "keys line 3: repeats the key of line 1");
  EXPECT_NE(error_of("a id=x\nb id=x role=operator\n").find("line 2: id 'x' has role client"),
            std::string::npos);
  EXPECT_NE(error_of("a id=no/slash\n").find("line 1: id 'no/slash'"), std::string::npos);
  EXPECT_NE(error_of("a id=\n").find("line 1: id ''"), std::string::npos);
  EXPECT_NE(error_of("a id=_other\n").find("line 1: id '_other'"), std::string::npos);
  EXPECT_NE(error_of("a role=admin\n").find("line 1: field 2"), std::string::npos);
  const std::string e = error_of("first-half second-half-of-a-secret\n");
  EXPECT_NE(e.find("cannot contain spaces"), std::string::npos) << e;
  EXPECT_EQ(e.find("second-half"), std::string::npos) << "the key is not echoed: " << e;
  EXPECT_NE(error_of(std::string(kMaxKeyBytes + 1, 'k')).find("longer than"), std::string::npos);
  std::string many;
  // Appended piece by piece: "k" + std::to_string(i) trips GCC 12's -Wrestrict false positive.
  for (size_t i = 0; i <= kMaxKeys; ++i) many.append("k").append(std::to_string(i)).append("\n");
  EXPECT_NE(error_of(many).find("more than 10000 keys"), std::string::npos);
}

struct TempFile {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("nonobtuse-keys-" + random_id());
  ~TempFile() { std::filesystem::remove(path); }
  // Written under another name and renamed, as a careful operator (or a Secret mount) does.
  void write(const std::string& text) const {
    const auto tmp = path.string() + ".tmp";
    std::ofstream(tmp) << text;
    std::filesystem::rename(tmp, path);
  }
};

TEST(KeyRing, AuthenticatesBearerKeysOnly) {
  const KeyRing ring("some-file", parse_api_keys("alpha id=a\nops role=operator\n", "keys"));
  ASSERT_TRUE(ring.enabled());
  const auto who = ring.authenticate("Bearer alpha");
  ASSERT_TRUE(who);
  EXPECT_EQ(who->key_id, "a");
  EXPECT_EQ(who->role, KeyRole::kClient);
  EXPECT_EQ(ring.authenticate("Bearer ops")->role, KeyRole::kOperator);
  for (const char* h : {"", "alpha", "Bearer ", "Bearer alph", "Bearer alphaa", "Basic alpha",
                        "bearer alpha", "Bearer  alpha"})
    EXPECT_FALSE(ring.authenticate(h)) << "'" << h << "'";
  EXPECT_FALSE(KeyRing("", {}).enabled());
}

TEST(KeyRing, ReloadSwapsTheKeysAndKeepsThemWhenTheFileIsBad) {
  TempFile file;
  file.write("alpha id=a\nbeta id=b\n");
  KeyRing ring(file.path.string(), read_api_keys(file.path.string()));
  EXPECT_FALSE(ring.reload(false)) << "unchanged file: nothing to do";

  file.write("beta id=b\ngamma id=c\n");
  auto r = ring.reload(false);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok) << r->error;
  EXPECT_EQ(r->keys, 2u);
  EXPECT_EQ(r->added_ids, std::vector<std::string>{"c"});
  EXPECT_EQ(r->removed_ids, std::vector<std::string>{"a"});
  EXPECT_FALSE(ring.authenticate("Bearer alpha")) << "a removed key fails at once";
  EXPECT_FALSE(ring.has_id("a"));
  EXPECT_TRUE(ring.has_id("c"));
  EXPECT_EQ(ring.authenticate("Bearer gamma")->key_id, "c");

  file.write("gamma id=c\ngamma id=c\n");
  r = ring.reload(false);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ok);
  EXPECT_NE(r->error.find("repeats the key"), std::string::npos) << r->error;
  EXPECT_EQ(r->keys, 2u) << "the keys in use stay";
  EXPECT_TRUE(ring.authenticate("Bearer beta"));
  EXPECT_FALSE(ring.reload(false)) << "the same bad file is not reported twice";

  std::filesystem::remove(file.path);
  r = ring.reload(false);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ok) << "a missing file is a failed reload";
  EXPECT_TRUE(ring.authenticate("Bearer beta"));

  file.write("beta id=b\n");
  r = ring.reload(true);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok);
  EXPECT_EQ(r->removed_ids, std::vector<std::string>{"c"});
  EXPECT_EQ(ring.count_by_role().at(KeyRole::kClient), 1u);
  r = ring.reload(true);
  ASSERT_TRUE(r) << "force reads an unchanged file too";
  EXPECT_TRUE(r->added_ids.empty() && r->removed_ids.empty());
}

std::shared_ptr<Job> job_of(const std::string& id, const std::string& owner) {
  MeshDocument doc;
  doc.format = MeshFormat::kGlb;
  return std::make_shared<Job>(id, owner.empty() ? "addr:x" : "key:" + owner, owner, JobSpec{},
                               std::move(doc), 1, 1, false);
}

TEST(Ownership, AJobIsVisibleToItsKeyIdAndOperatorsOnly) {
  const auto job = job_of("j", "a");
  EXPECT_TRUE(may_access(*job, {"a", KeyRole::kClient}));
  EXPECT_FALSE(may_access(*job, {"b", KeyRole::kClient}));
  EXPECT_FALSE(may_access(*job, {"", KeyRole::kClient}));
  EXPECT_TRUE(may_access(*job, {"ops", KeyRole::kOperator}));
  EXPECT_TRUE(may_access(*job_of("k", ""), {"", KeyRole::kClient})) << "no keys: anyone";
}

TEST(Ownership, TheStoreCountsActiveJobsByOwner) {
  JobStore store(60, 1 << 20);
  for (const auto& [id, owner] : {std::pair{"1", "a"}, {"2", "a"}, {"3", "b"}}) {
    ASSERT_TRUE(store.reserve(1));
    store.insert(job_of(id, owner));
  }
  auto done = store.find("2");
  {
    std::lock_guard lock(done->mutex);
    done->status = JobStatus::kSucceeded;
  }
  store.finished(done, 0);
  const auto active = store.active_by_owner();
  EXPECT_EQ(active.at("a"), 1);
  EXPECT_EQ(active.at("b"), 1);
  EXPECT_EQ(store.active_jobs("key:a"), 1);
}

TEST(LabelBudget, TheFirstValuesKeepTheirLabelLaterOnesShareOne) {
  LabelBudget budget(2);
  EXPECT_EQ(budget.admit("a"), "a");
  EXPECT_EQ(budget.admit("b"), "b");
  EXPECT_EQ(budget.admit("c"), LabelBudget::kOther);
  EXPECT_EQ(budget.admit("a"), "a");
  EXPECT_EQ(LabelBudget(0).admit("a"), LabelBudget::kOther);
}

}  // namespace
}  // namespace nonobtuse::server
