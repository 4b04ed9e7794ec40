// The request helpers of solver/base/include/vpsc/http_message.hpp on hostile input: repeated parameters,
// %-escapes good and bad, empty names, '+' and '#', cookies in every spacing, header names in any case,
// and very long targets and headers (linear, nothing recursive).
#include <gtest/gtest.h>

#include <string>

#include "vpsc/http_message.hpp"

namespace vpsc::http {
namespace {

Request requestFor(const std::string& target) {
  Request r;
  r.method = "GET";
  r.target = target;
  return r;
}

TEST(HttpMessage, PathIsTheTargetBeforeQueryOrFragmentAndNotDecoded) {
  EXPECT_EQ(requestFor("/").path(), "/");
  EXPECT_EQ(requestFor("/ws?token=ab").path(), "/ws");
  EXPECT_EQ(requestFor("/console.js#x?y").path(), "/console.js");
  EXPECT_EQ(requestFor("/a%2Eb?c").path(), "/a%2Eb");  // routing sees one spelling only
  EXPECT_EQ(requestFor("").path(), "");
  EXPECT_EQ(requestFor("?token=ab").path(), "");
}

TEST(HttpMessage, QueryParamDecodesEscapesAndPlus) {
  const Request r = requestFor("/?token=0123abcd&name=J%C3%BCrgen+M%20x&empty=&bare&pct=%25");
  EXPECT_EQ(r.queryParam("token"), "0123abcd");
  EXPECT_EQ(r.queryParam("name"), "J\xC3\xBCrgen M x");
  EXPECT_EQ(r.queryParam("empty"), "");
  EXPECT_EQ(r.queryParam("bare"), "");
  EXPECT_EQ(r.queryParam("pct"), "%");
  EXPECT_EQ(r.queryParam("absent"), "");
  EXPECT_EQ(r.queryParam("TOKEN"), "") << "names are case-sensitive";
  // An escaped name is its decoded self.
  EXPECT_EQ(requestFor("/?t%6Fken=x").queryParam("token"), "x");
  // Upper- and lower-case hex digits both.
  EXPECT_EQ(requestFor("/?v=%2f%2F").queryParam("v"), "//");
}

TEST(HttpMessage, ARepeatedParameterGivesItsFirstValueAndIsCounted) {
  const std::string target = "/?token=first&token=second&other=1&token=";
  EXPECT_EQ(queryParam(target, "token"), "first");
  EXPECT_EQ(queryParamCount(target, "token"), 3u);
  EXPECT_EQ(queryParamCount(target, "other"), 1u);
  EXPECT_EQ(queryParamCount(target, "none"), 0u);
  EXPECT_EQ(queryParamCount("/", "token"), 0u);
}

TEST(HttpMessage, BadEscapesAreNobodysValue) {
  for (const std::string bad : {"%zz", "%4", "%", "ab%g1", "%%41"}) {
    SCOPED_TRACE(bad);
    std::string out;
    EXPECT_FALSE(percentDecode(bad, true, &out));
    EXPECT_EQ(requestFor("/?token=" + bad).queryParam("token"), "");
  }
  // A malformed first value does not hide a well-formed later one, nor does a malformed name.
  EXPECT_EQ(requestFor("/?token=%zz&token=good").queryParam("token"), "good");
  EXPECT_EQ(requestFor("/?tok%zzen=x&token=y").queryParam("token"), "y");
  // A trailing '%' of a name ends nothing else.
  EXPECT_EQ(requestFor("/?a%=1&a=2").queryParam("a"), "2");
}

TEST(HttpMessage, EmptyNamesAndEmptyPairsAreSkipped) {
  const Request r = requestFor("/?=x&&=&token=t&");
  EXPECT_EQ(r.queryParam(""), "") << "no parameter has the empty name";
  EXPECT_EQ(r.queryParam("token"), "t");
  EXPECT_EQ(requestFor("/?").queryParam("token"), "");
  EXPECT_EQ(requestFor("/?&&&").queryParam("token"), "");
  EXPECT_EQ(requestFor("/?token=a=b").queryParam("token"), "a=b") << "the value runs to the next '&'";
}

TEST(HttpMessage, TheFragmentIsNotPartOfTheQuery) {
  EXPECT_EQ(requestFor("/?token=ab#frag&token=cd").queryParam("token"), "ab");
  EXPECT_EQ(requestFor("/#?token=ab").queryParam("token"), "") << "a '?' after '#' starts no query";
  EXPECT_EQ(targetQuery("/p#x?y"), "");
  EXPECT_EQ(targetQuery("/p?x#y"), "x");
}

TEST(HttpMessage, ADecodedNulIsAByteNotAnEnd) {
  const std::string value = requestFor("/?token=ab%00cd").queryParam("token");
  EXPECT_EQ(value, std::string("ab\0cd", 5));
}

TEST(HttpMessage, CookiesInEverySpacingQuotedAndRepeated) {
  Request r;
  r.headers = {{"host", "127.0.0.1"},
               {"cookie", "a=1;vpsc_console_token=0123;  b = two ;c=\"quoted\" ; empty=; =nameless"}};
  EXPECT_EQ(r.cookie("vpsc_console_token"), "0123");
  EXPECT_EQ(r.cookie("a"), "1");
  EXPECT_EQ(r.cookie("b"), "two");
  EXPECT_EQ(r.cookie("c"), "quoted");
  EXPECT_EQ(r.cookie("empty"), "");
  EXPECT_EQ(r.cookie(""), "");
  EXPECT_EQ(r.cookie("absent"), "");
  EXPECT_EQ(r.cookie("A"), "") << "cookie names are case-sensitive";
  // The first of a repeated name; two Cookie headers joined by a server's parser with ", ".
  EXPECT_EQ(cookieValue("t=first; t=second", "t"), "first");
  EXPECT_EQ(cookieValue("x=1, t=joined", "t"), "joined");
  // A name that merely ends or starts like the wanted one is another cookie.
  EXPECT_EQ(cookieValue("xt=1; tt=2", "t"), "");
  // A lone quote is kept as sent.
  EXPECT_EQ(cookieValue("t=\"", "t"), "\"");
  // No cookie header at all.
  EXPECT_EQ(Request{}.cookie("t"), "");
}

TEST(HttpMessage, CookiesAcrossSeveralCookieHeaders) {
  Request r;
  r.headers = {{"cookie", "a=1"}, {"cookie", "t=second-header"}};
  EXPECT_EQ(r.cookie("t"), "second-header");
  EXPECT_EQ(r.cookie("a"), "1");
}

TEST(HttpMessage, HeaderNamesInAnyCaseAndTheFirstOfARepeatedOne) {
  Request r;
  r.headers = {{"origin", "https://127.0.0.1:18870"}, {"x-empty", ""}, {"origin", "https://evil.example"}};
  EXPECT_EQ(r.header("Origin"), "https://127.0.0.1:18870");
  EXPECT_EQ(r.header("ORIGIN"), "https://127.0.0.1:18870");
  EXPECT_EQ(r.header("host"), "");
  EXPECT_TRUE(r.hasHeader("X-Empty"));
  EXPECT_EQ(r.header("x-empty"), "");
  EXPECT_FALSE(r.hasHeader("host"));
  Response response;
  response.headers = {{"Content-Type", "text/html"}};
  EXPECT_EQ(response.header("content-type"), "text/html");
  EXPECT_EQ(response.header("cache-control"), "");
}

TEST(HttpMessage, VeryLongTargetsAndHeadersParseLinearly) {
  // 1 MiB of parameters before the one wanted, and one 1 MiB value; a cookie header of 100000 cookies.
  std::string target = "/?";
  for (int i = 0; i < 100000; ++i) target += "p" + std::to_string(i) + "=v&";
  const std::string big(1 << 20, 'x');
  target += "token=" + big;
  const Request r = requestFor(target);
  EXPECT_EQ(r.queryParam("token"), big);
  EXPECT_EQ(r.queryParam("p99999"), "v");
  EXPECT_EQ(queryParamCount(target, "p5"), 1u);
  std::string cookies;
  for (int i = 0; i < 100000; ++i) cookies += "c" + std::to_string(i) + "=" + std::to_string(i) + "; ";
  cookies += "t=last";
  EXPECT_EQ(cookieValue(cookies, "t"), "last");
  EXPECT_EQ(cookieValue(cookies, "c77777"), "77777");
  // A long run of escapes decodes to the bytes.
  std::string escaped;
  for (int i = 0; i < 100000; ++i) escaped += "%41";
  EXPECT_EQ(requestFor("/?a=" + escaped).queryParam("a"), std::string(100000, 'A'));
}

}  // namespace
}  // namespace vpsc::http
