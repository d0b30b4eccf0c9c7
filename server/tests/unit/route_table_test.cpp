// The route table: path patterns, the resource a path names and the methods it takes, and the
// router's table against protocol/openapi.yaml.

#include "route_table.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>

#include "easel/pipeline/resources.hpp"
#include "router.hpp"

namespace easel::server {
namespace {

using boost::beast::http::verb;

TEST(PathPatternTest, MatchesLiteralsAndNamesItsParameters) {
  const PathPattern p("/v1/jobs/{id}/artifacts/{name}");
  const auto m = p.match("/v1/jobs/abc/artifacts/canvas.png");
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->at("id"), "abc");
  EXPECT_EQ(m->at("name"), "canvas.png");
  EXPECT_FALSE(p.match("/v1/jobs/abc/artifacts").has_value());
  EXPECT_FALSE(p.match("/v1/jobs/abc/artifact/canvas.png").has_value());
  EXPECT_FALSE(p.match("/v1/jobs/abc/artifacts/canvas.png/more").has_value());
}

TEST(PathPatternTest, AParameterStopsAtASlashAndMayBeEmpty) {
  const PathPattern p("/v1/captures/{capture}");
  EXPECT_FALSE(p.match("/v1/captures/a/b").has_value());
  const auto empty = p.match("/v1/captures/");
  ASSERT_TRUE(empty.has_value());
  EXPECT_EQ(empty->at("capture"), "");
}

TEST(PathPatternTest, ALiteralAfterAParameterInOneSegment) {
  const PathPattern p("/v1/jobs/{id}:cancel");
  EXPECT_EQ(p.match("/v1/jobs/abc:cancel")->at("id"), "abc");
  EXPECT_EQ(p.match("/v1/jobs/a:b:cancel")->at("id"), "a:b");
  EXPECT_FALSE(p.match("/v1/jobs/abc:pause").has_value());
  EXPECT_FALSE(p.match("/v1/jobs/abc:cancelled").has_value());
}

TEST(PathPatternTest, MalformedPatternsAreRefused) {
  for (const char* bad : {"v1/jobs", "/v1/{id", "/v1/id}", "/v1/{}", "/v1/{a}{b}", "/{a}/{a}"}) {
    EXPECT_THROW(PathPattern{bad}, std::invalid_argument) << bad;
  }
}

TEST(RouteTableTest, TheMostSpecificPatternNamesTheResource) {
  const RouteTable<int> table = {{verb::get, "/v1/jobs/{id}", 1},
                                 {verb::post, "/v1/jobs/{id}:cancel", 2},
                                 {verb::get, "/v1/jobs", 3},
                                 {verb::post, "/v1/jobs", 4}};
  const auto cancel = table.find(verb::post, "/v1/jobs/abc:cancel");
  ASSERT_TRUE(cancel.has_value());
  EXPECT_EQ(cancel->handler, 2);
  EXPECT_EQ(cancel->params.at("id"), "abc");
  const auto get_cancel = table.find(verb::get, "/v1/jobs/abc:cancel");
  ASSERT_TRUE(get_cancel.has_value());
  EXPECT_FALSE(get_cancel->handler.has_value());
  EXPECT_EQ(get_cancel->allow, "POST");
  // Another action is the job resource with an odd id, for the router to refuse.
  EXPECT_EQ(table.find(verb::get, "/v1/jobs/abc:explode")->params.at("id"), "abc:explode");
}

TEST(RouteTableTest, AllowListsTheResourcesMethodsInTheTablesOrder) {
  const RouteTable<int> table = {{verb::get, "/v1/jobs", 3}, {verb::post, "/v1/jobs", 4}};
  const auto put = table.find(verb::put, "/v1/jobs");
  ASSERT_TRUE(put.has_value());
  EXPECT_FALSE(put->handler.has_value());
  EXPECT_EQ(put->allow, "GET, POST");
  EXPECT_EQ(table.find(verb::post, "/v1/jobs")->handler, 4);
  EXPECT_FALSE(table.find(verb::get, "/v1/job").has_value());
  EXPECT_FALSE(table.find(verb::get, "/v1/jobs/").has_value());
}

TEST(RouteTableTest, AMethodTwiceForOnePatternIsRefused) {
  EXPECT_THROW((RouteTable<int>{{verb::get, "/a", 1}, {verb::get, "/a", 2}}),
               std::invalid_argument);
}

// Every path and method of the OpenAPI document, read from its `paths:` section.
std::set<std::pair<std::string, std::string>> openapi_operations() {
  std::ifstream in(pipeline::find_resource("protocol/openapi.yaml"));
  const std::regex path_line(R"(^  (/\S*):\s*$)");
  const std::regex method_line(R"(^    (get|put|post|delete|patch|head|options|trace):\s*$)");
  std::set<std::pair<std::string, std::string>> out;
  bool in_paths = false;
  std::string path;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.front() != ' ' && line.front() != '#') {
      in_paths = line == "paths:";
    }
    std::smatch m;
    if (!in_paths) {
      continue;
    }
    if (std::regex_match(line, m, path_line)) {
      path = m[1];
    } else if (!path.empty() && std::regex_match(line, m, method_line)) {
      std::string method = m[1];
      for (char& c : method) {
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      }
      out.emplace(method, path);
    }
  }
  return out;
}

TEST(RouterTableTest, EveryRouteIsInTheOpenApiDocumentAndEveryOperationHasARoute) {
  const auto documented = openapi_operations();
  ASSERT_GE(documented.size(), 20U) << "the document's paths were not read";
  std::set<std::pair<std::string, std::string>> routed;
  for (const auto& [method, pattern] : Router::route_list()) {
    const bool fresh =
        routed.emplace(std::string(boost::beast::http::to_string(method)), pattern).second;
    EXPECT_TRUE(fresh) << pattern;
  }
  for (const auto& op : routed) {
    EXPECT_TRUE(documented.contains(op))
        << op.first << " " << op.second << " is not in openapi.yaml";
  }
  for (const auto& op : documented) {
    EXPECT_TRUE(routed.contains(op)) << op.first << " " << op.second << " has no route";
  }
}

}  // namespace
}  // namespace easel::server
