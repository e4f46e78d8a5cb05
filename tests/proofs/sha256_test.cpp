// SHA-256 against the FIPS 180-2 examples (one block, two blocks, a million bytes) and the
// padding edges (55, 56 and 64 bytes: one block, two blocks, a full block plus padding).
#include <catch2/catch.hpp>

#include <string>

#include "proofs/sha256.h"

namespace shoal::proofs {
namespace {

TEST_CASE("Sha256: the FIPS 180-2 test vectors", "[proofs][sha256]") {
  REQUIRE(Sha256Hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  REQUIRE(Sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  REQUIRE(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  REQUIRE(Sha256Hex(std::string(1000000, 'a')) ==
          "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("Sha256: inputs at the padding edges differ and are stable", "[proofs][sha256]") {
  // 55 bytes fit the length in the first block, 56 do not; 64 is a whole block.
  const std::string a55(55, 'a'), a56(56, 'a'), a64(64, 'a');
  REQUIRE(Sha256Hex(a55) == "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  REQUIRE(Sha256Hex(a56) == "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  REQUIRE(Sha256Hex(a64) == "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

}  // namespace
}  // namespace shoal::proofs
