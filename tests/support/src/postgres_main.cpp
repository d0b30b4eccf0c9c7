// easel-test-postgres: a scratch PostgreSQL server for the tests that run `easel serve` as a
// process. Prints one line, the URI of a fresh database (postgresql://easel:…@127.0.0.1:PORT/db_1),
// then keeps the server until its standard input closes, and removes it. Exits 77, saying why,
// when PostgreSQL is not installed (the caller skips), 1 when it is but does not start.

#include <iostream>
#include <string>

#include "easel/testing/postgres_server.hpp"

int main() {
  try {
    std::string why_not;
    auto* pg = easel::testing::PostgresServer::shared(why_not);
    if (pg == nullptr) {
      std::cerr << "easel-test-postgres: PostgreSQL is not available: " << why_not << "\n";
      return 77;
    }
    std::cout << pg->create_database() << std::endl;
    std::string line;
    while (std::getline(std::cin, line)) {
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "easel-test-postgres: " << e.what() << "\n";
    return 1;
  }
}
