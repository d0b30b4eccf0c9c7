#include "static_files.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "easel/testing/test_support.hpp"

namespace easel::server {
namespace fs = std::filesystem;
namespace http = boost::beast::http;
namespace {

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string header(const Reply& r, const std::string& name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) return v;
  }
  return "";
}

// A served folder with a secret next to it, a symlink out of it and a vendored module.
class StaticFilesTest : public ::testing::Test {
 protected:
  StaticFilesTest() {
    write(scratch_ / "web" / "index.html", "<!doctype html>");
    write(scratch_ / "web" / "ui" / "main.js", "export {}");
    write(scratch_ / "web" / "ui" / "style.css", "body{}");
    write(scratch_ / "web" / "ui" / ".hidden.js", "x");
    write(scratch_ / "web" / "ui" / "notes.txt", "x");
    write(scratch_ / "web" / "package.json", "{}");
    write(scratch_ / "web" / "node_modules" / "three" / "build" / "three.module.js", "m");
    write(scratch_ / "web" / "node_modules" / "three" / "examples" / "jsm" / "loaders" / "L.js",
          "l");
    write(scratch_ / "web" / "node_modules" / "three" / "package.json", "{}");
    write(scratch_ / "web" / "node_modules" / "playwright-core" / "index.js", "p");
    write(scratch_ / "web-evil" / "ui" / "x.js", "evil");
    write(scratch_ / "secret.js", "secret");
    fs::create_symlink(scratch_ / "secret.js", scratch_ / "web" / "ui" / "link-out.js");
    fs::create_symlink(scratch_ / "web" / "ui" / "main.js", scratch_ / "web" / "ui" / "link-in.js");
    options_.dir = scratch_ / "web";
  }

  [[nodiscard]] Reply get(const std::string& path, std::string_view inm = "") const {
    const StaticFiles files(options_, {{"params", {{"a", {{"k", 1}}}}}});
    auto r = files.handle(http::verb::get, path, inm);
    EXPECT_TRUE(r.has_value()) << path;
    return r ? *r : Reply{};
  }

  testing::ScratchDir scratch_{"easel-static"};
  DashboardOptions options_;
};

TEST(PlainRelativePath, AcceptsPlainPaths) {
  EXPECT_EQ(plain_relative_path("main.js"), fs::path("main.js"));
  EXPECT_EQ(plain_relative_path("three/build/three.module.js"),
            fs::path("three") / "build" / "three.module.js");
  EXPECT_EQ(plain_relative_path("a_b-c.d.png"), fs::path("a_b-c.d.png"));
}

TEST(PlainRelativePath, RefusesEveryTraversalShape) {
  for (const char* bad : {"",
                          "..",
                          "../secret.js",
                          "ui/../../secret.js",
                          "./main.js",
                          "a/./b.js",
                          "a//b.js",
                          "/abs.js",
                          "a/",
                          ".hidden",
                          "%2e%2e/secret.js",
                          "..%2fsecret.js",
                          "%2E%2E%2Fsecret.js",
                          "a\\..\\b.js",
                          "..\\secret.js",
                          "c:/x.js",
                          "a/b.js?x",
                          "a b.js",
                          "a\tb.js",
                          "\xc0\xae\xc0\xae/x.js"}) {
    EXPECT_FALSE(plain_relative_path(bad).has_value()) << bad;
  }
  EXPECT_FALSE(plain_relative_path(std::string("a\0b.js", 6)).has_value());
  EXPECT_FALSE(plain_relative_path(std::string(600, 'a')).has_value());
  std::string deep;
  for (int i = 0; i < 20; ++i)
    deep += "d/";
  EXPECT_FALSE(plain_relative_path(deep + "x.js").has_value());
}

TEST_F(StaticFilesTest, ResolveInsideFollowsSymlinksButNeverLeavesTheRoot) {
  const fs::path root = scratch_ / "web";
  EXPECT_TRUE(resolve_inside(root, "ui/main.js").has_value());
  EXPECT_TRUE(resolve_inside(root, "ui/link-in.js").has_value());
  EXPECT_FALSE(resolve_inside(root, "ui/link-out.js").has_value());
  EXPECT_FALSE(resolve_inside(root, "../secret.js").has_value());
  EXPECT_FALSE(resolve_inside(root, "../web-evil/ui/x.js").has_value());
  EXPECT_FALSE(resolve_inside(root, scratch_ / "secret.js").has_value());
  EXPECT_FALSE(resolve_inside(root, "ui").has_value());  // a folder is not a file
  EXPECT_FALSE(resolve_inside(root, "ui/missing.js").has_value());
  EXPECT_FALSE(resolve_inside(root, ".").has_value());
}

TEST_F(StaticFilesTest, ServesTheIndexAndAppFilesWithTheirTypesAndValidators) {
  const Reply index = get("/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  ASSERT_TRUE(index.file.has_value());
  EXPECT_EQ(index.file->filename(), "index.html");
  EXPECT_EQ(header(index, "Cache-Control"), "no-cache");
  EXPECT_EQ(header(index, "X-Content-Type-Options"), "nosniff");
  EXPECT_FALSE(header(index, "ETag").empty());

  EXPECT_EQ(get("/index.html").file, index.file);
  const Reply js = get("/ui/main.js");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(js.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(get("/ui/style.css").content_type, "text/css; charset=utf-8");
  EXPECT_NE(header(js, "ETag"), header(index, "ETag"));
}

TEST_F(StaticFilesTest, AnswersNotModifiedForAMatchingEntityTag) {
  const std::string etag = header(get("/ui/main.js"), "ETag");
  ASSERT_FALSE(etag.empty());
  const Reply again = get("/ui/main.js", etag);
  EXPECT_EQ(again.status, 304);
  EXPECT_FALSE(again.file.has_value());
  EXPECT_TRUE(again.body.empty());
  EXPECT_EQ(get("/ui/main.js", "\"other\", W/" + etag).status, 304);
  EXPECT_EQ(get("/ui/main.js", "*").status, 304);
  EXPECT_EQ(get("/ui/main.js", "\"other\"").status, 200);
  // A changed file gets a new tag.
  write(scratch_ / "web" / "ui" / "main.js", "export const changed = true;");
  EXPECT_EQ(get("/ui/main.js", etag).status, 200);
}

TEST_F(StaticFilesTest, TraversalAttemptsNeverReachAFileOutsideTheRoot) {
  for (const char* path :
       {"/ui/../secret.js", "/ui/..%2fsecret.js", "/ui/%2e%2e/%2e%2e/secret.js",
        "/ui/..%2F..%2Fsecret.js", "/ui/..\\..\\secret.js", "/ui//etc/passwd", "/ui/.hidden.js",
        "/vendor/../../secret.js", "/vendor/three/../../../secret.js", "/ui/", "/vendor/"}) {
    const Reply r = get(path);
    EXPECT_TRUE(r.status == 400 || r.status == 404) << path << " → " << r.status;
    EXPECT_FALSE(r.file.has_value()) << path;
    EXPECT_EQ(r.content_type, "application/problem+json") << path;
  }
  const Reply out = get("/ui/link-out.js");
  EXPECT_EQ(out.status, 404);
  EXPECT_FALSE(out.file.has_value());
  EXPECT_EQ(get("/ui/link-in.js").status, 200);
}

TEST_F(StaticFilesTest, ServesOnlyTheVendoredModulesThePageImports) {
  const Reply three = get("/vendor/three/build/three.module.js");
  EXPECT_EQ(three.status, 200);
  EXPECT_EQ(header(three, "Cache-Control"), "public, max-age=86400");
  EXPECT_EQ(get("/vendor/three/examples/jsm/loaders/L.js").status, 200);
  for (const char* path : {"/vendor/three/package.json", "/vendor/playwright-core/index.js",
                           "/ui/node_modules/three/build/three.module.js"}) {
    const Reply r = get(path);
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_FALSE(r.file.has_value()) << path;
  }
}

TEST_F(StaticFilesTest, RefusesUnknownTypesMissingFilesLargeFilesAndOtherMethods) {
  EXPECT_EQ(get("/ui/notes.txt").status, 404);
  EXPECT_EQ(get("/ui/missing.js").status, 404);
  options_.max_file_bytes = 4;
  EXPECT_EQ(get("/ui/main.js").status, 404);
  const StaticFiles files(options_, {});
  const auto post = files.handle(http::verb::post, "/", "");
  ASSERT_TRUE(post.has_value());
  EXPECT_EQ(post->status, 405);
  EXPECT_EQ(header(*post, "Allow"), "GET");
  EXPECT_FALSE(files.handle(http::verb::get, "/other", "").has_value());
  EXPECT_FALSE(files.handle(http::verb::get, "/uix/main.js", "").has_value());
}

TEST_F(StaticFilesTest, ServesTheGeneratedBootstrap) {
  const Reply r = get("/ui/bootstrap.json");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(nlohmann::json::parse(r.body)["params"]["a"]["k"], 1);
}

TEST_F(StaticFilesTest, TurnedOffOrMissingTheIndexSaysSoAndNothingElseIsServed) {
  options_.enabled = false;
  const StaticFiles off(options_, {});
  EXPECT_TRUE(off.root().empty());
  const auto index = off.handle(http::verb::get, "/", "");
  ASSERT_TRUE(index.has_value());
  EXPECT_EQ(index->status, 200);
  EXPECT_NE(index->body.find("turned off"), std::string::npos);
  EXPECT_EQ(off.handle(http::verb::get, "/ui/main.js", "")->status, 404);

  options_.enabled = true;
  options_.dir = scratch_ / "nowhere";
  const StaticFiles missing(options_, {});
  EXPECT_NE(missing.handle(http::verb::get, "/", "")->body.find("no index.html"),
            std::string::npos);
  EXPECT_FALSE(missing.handle(http::verb::get, "/vendor/three/build/three.module.js", "")->file);
}

TEST(DashboardBootstrap, HoldsTheDefaultsOfEveryStageInOrder) {
  const ServerOptions options;  // the real pipeline's stages
  const auto b = dashboard_bootstrap(options);
  ASSERT_TRUE(b["stages"].is_array());
  EXPECT_EQ(b["stages"].size(), options.stages().size());
  ASSERT_FALSE(b["params"].empty());
  for (const auto& [name, section] : b["params"].items()) {
    EXPECT_NE(std::find(b["stages"].begin(), b["stages"].end(), name), b["stages"].end()) << name;
    EXPECT_TRUE(section.is_object()) << name;
  }
}

TEST(DashboardMediaType, KnowsThePageTypesAndNothingElse) {
  EXPECT_EQ(dashboard_media_type("a.html"), "text/html; charset=utf-8");
  EXPECT_EQ(dashboard_media_type("a.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(dashboard_media_type("a.svg"), "image/svg+xml");
  EXPECT_EQ(dashboard_media_type("a.png"), "image/png");
  EXPECT_EQ(dashboard_media_type("a.json"), "application/json");
  EXPECT_EQ(dashboard_media_type("a.wasm"), "application/wasm");
  EXPECT_FALSE(dashboard_media_type("a.txt").has_value());
  EXPECT_FALSE(dashboard_media_type("Makefile").has_value());
  EXPECT_FALSE(dashboard_media_type("a.js.map").has_value());
}

}  // namespace
}  // namespace easel::server
