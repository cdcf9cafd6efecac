// The MCAP writer and reader (components/mcap) against the specification's record layout, field by field:
// every record's bytes are written out here by hand from the specification's tables (opcode, uint64
// content length, little-endian fields, uint32-prefixed strings, maps and arrays), then a whole file's
// structure: magic, header, chunks and their message indexes, Data End's CRC, the summary grouped by
// opcode, summary offsets, footer and its CRC, for every compression.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>
#include <type_traits>

#include "mrlc/mcap/compression.h"
#include "mrlc/mcap/reader.h"
#include "mrlc/mcap/records.h"
#include "mrlc/mcap/sequence_gaps.h"
#include "mrlc/mcap/writer.h"

namespace mcap = mrlc::mcap;
using mcap::Bytes;

namespace {

// Byte builders, to write the expected records as the specification's tables read.
struct B {
  Bytes b;
  B& u8(std::uint8_t v) {
    b.push_back(v);
    return *this;
  }
  B& u16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  B& u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  B& u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  B& raw(const std::string& s) {
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
  B& str(const std::string& s) { return u32(static_cast<std::uint32_t>(s.size())).raw(s); }
  B& bytes(std::initializer_list<std::uint8_t> v) {
    b.insert(b.end(), v.begin(), v.end());
    return *this;
  }
};
/// <opcode><uint64 length><content>
Bytes record(std::uint8_t op, const B& content) {
  B r;
  r.u8(op).u64(content.b.size());
  r.b.insert(r.b.end(), content.b.begin(), content.b.end());
  return r.b;
}
template <class R>
Bytes encoded(const R& r) {
  Bytes out;
  mcap::append_record(out, r);
  return out;
}
mcap::RecordView view(const Bytes& b) {
  std::size_t at = 0;
  return mcap::next_record(b.data(), b.size(), at);
}

TEST(SequenceGaps, CountsWhatIsMissingBetweenEachWritersSamplesOnly) {
  mrlc::mcap::SequenceGaps gaps;
  gaps.add("a", 1);
  gaps.add("a", 2);
  gaps.add("a", 5);  // 3 and 4 never came
  gaps.add("b", 7);  // joined b late: 6 sent before, not lost
  gaps.add("b", 8);
  gaps.add("a", 5);  // a repeat is no gap
  gaps.add("b", 10);
  EXPECT_EQ(gaps.lost(), 3u);
  EXPECT_EQ(gaps.before_first(), 6u);
  EXPECT_EQ(gaps.writers(), 2u);
  gaps.add("a", 6);
  EXPECT_EQ(gaps.lost(), 3u);
}

TEST(SequenceGaps, ALateSampleLowersNothingTheHighestSoFarStaysTheMark) {
  // 5, then 3 out of order, then 6: no sample after the first is missing, nothing is lost.
  mrlc::mcap::SequenceGaps gaps;
  gaps.add("a", 5);
  gaps.add("a", 3);
  gaps.add("a", 6);
  EXPECT_EQ(gaps.lost(), 0u);
  EXPECT_EQ(gaps.before_first(), 4u);
  gaps.add("a", 2);
  gaps.add("a", 9);  // 7 and 8 never came
  EXPECT_EQ(gaps.lost(), 2u);
}

TEST(Crc32, CheckValueOfTheIsoHdlcCrc) {
  EXPECT_EQ(mcap::crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(mcap::crc32("", 0), 0u);
  EXPECT_EQ(mcap::crc32("56789", 5, mcap::crc32("1234", 4)), 0xCBF43926u);  // chained
}

TEST(Records, MagicIsVersionZero) {
  const Bytes magic(std::begin(mcap::kMagic), std::end(mcap::kMagic));
  EXPECT_EQ(magic, (Bytes{0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'}));
}

TEST(Records, Header) {
  // op 0x01: profile String, library String
  const Bytes expected = record(0x01, B().str("").str("lib"));
  EXPECT_EQ(encoded(mcap::Header{"", "lib"}), expected);
  EXPECT_EQ(expected.size(), 1u + 8 + 4 + 4 + 3);
  const mcap::Header h = mcap::parse_header(view(expected));
  EXPECT_EQ(h.library, "lib");
}

TEST(Records, Footer) {
  // op 0x02: summary_start uint64, summary_offset_start uint64, summary_crc uint32
  const Bytes expected = record(0x02, B().u64(0x1122334455667788).u64(0x99).u32(0xDEADBEEF));
  EXPECT_EQ(encoded(mcap::Footer{0x1122334455667788, 0x99, 0xDEADBEEF}), expected);
  EXPECT_EQ(expected.size(), 29u);  // fixed: readers find it 37 bytes before the end of the file
  const mcap::Footer f = mcap::parse_footer(view(expected));
  EXPECT_EQ(f.summary_start, 0x1122334455667788u);
  EXPECT_EQ(f.summary_offset_start, 0x99u);
  EXPECT_EQ(f.summary_crc, 0xDEADBEEFu);
}

TEST(Records, Schema) {
  // op 0x03: id uint16, name String, encoding String, data uint32-prefixed bytes
  const Bytes expected = record(0x03, B().u16(7).str("a::B").str("omgidl").str("struct B {};"));
  EXPECT_EQ(encoded(mcap::Schema{7, "a::B", "omgidl", "struct B {};"}), expected);
  const mcap::Schema s = mcap::parse_schema(view(expected));
  EXPECT_EQ(s.id, 7);
  EXPECT_EQ(s.name, "a::B");
  EXPECT_EQ(s.encoding, "omgidl");
  EXPECT_EQ(s.data, "struct B {};");
}

TEST(Records, Channel) {
  // op 0x04: id uint16, schema_id uint16, topic String, message_encoding String, metadata Map<string, string>
  // (uint32 byte length of the entries, then key String, value String, ...)
  const Bytes expected = record(
      0x04,
      B().u16(3).u16(7).str("t/x").str("cdr").u32(4 + 1 + 4 + 2 + 4 + 1 + 4 + 0).str("a").str("bc").str("d").str(""));
  EXPECT_EQ(encoded(mcap::Channel{3, 7, "t/x", "cdr", {{"a", "bc"}, {"d", ""}}}), expected);
  const mcap::Channel c = mcap::parse_channel(view(expected));
  EXPECT_EQ(c.id, 3);
  EXPECT_EQ(c.schema_id, 7);
  EXPECT_EQ(c.topic, "t/x");
  EXPECT_EQ(c.message_encoding, "cdr");
  EXPECT_EQ(c.metadata, (mcap::StringMap{{"a", "bc"}, {"d", ""}}));
}

TEST(Records, Message) {
  // op 0x05: channel_id uint16, sequence uint32, log_time uint64, publish_time uint64, data (the rest)
  const Bytes expected = record(0x05, B().u16(2).u32(0x01020304).u64(1000).u64(999).bytes({0, 1, 0, 0, 42}));
  const std::uint8_t data[] = {0, 1, 0, 0, 42};
  Bytes out;
  mcap::append_message(out, {2, 0x01020304, 1000, 999}, data, sizeof data);
  EXPECT_EQ(out, expected);
  const std::uint8_t* p = nullptr;
  std::size_t n = 0;
  const mcap::MessageFields f = mcap::parse_message(view(expected), p, n);
  EXPECT_EQ(f.channel_id, 2);
  EXPECT_EQ(f.sequence, 0x01020304u);
  EXPECT_EQ(f.log_time, 1000u);
  EXPECT_EQ(f.publish_time, 999u);
  ASSERT_EQ(n, 5u);
  EXPECT_EQ(p[4], 42);
}

TEST(Records, Chunk) {
  // op 0x06: message_start_time, message_end_time, uncompressed_size uint64, uncompressed_crc uint32,
  // compression String, records uint64-prefixed bytes
  const Bytes expected = record(0x06, B().u64(10).u64(20).u64(3).u32(0xABCD).str("zstd").u64(2).bytes({9, 8}));
  mcap::Chunk c{10, 20, 3, 0xABCD, "zstd", {9, 8}};
  EXPECT_EQ(encoded(c), expected);
  const mcap::Chunk back = mcap::parse_chunk(view(expected));
  EXPECT_EQ(back.message_start_time, 10u);
  EXPECT_EQ(back.message_end_time, 20u);
  EXPECT_EQ(back.uncompressed_size, 3u);
  EXPECT_EQ(back.uncompressed_crc, 0xABCDu);
  EXPECT_EQ(back.compression, "zstd");
  EXPECT_EQ(back.records, (Bytes{9, 8}));
}

TEST(Records, MessageIndex) {
  // op 0x07: channel_id uint16, records Array<Tuple<Timestamp, uint64>> (uint32 byte length first)
  const Bytes expected = record(0x07, B().u16(5).u32(32).u64(100).u64(0).u64(200).u64(77));
  EXPECT_EQ(encoded(mcap::MessageIndex{5, {{100, 0}, {200, 77}}}), expected);
  const mcap::MessageIndex m = mcap::parse_message_index(view(expected));
  EXPECT_EQ(m.channel_id, 5);
  EXPECT_EQ(m.records, (std::vector<std::pair<std::uint64_t, std::uint64_t>>{{100, 0}, {200, 77}}));
}

TEST(Records, ChunkIndex) {
  // op 0x08: message_start_time, message_end_time, chunk_start_offset, chunk_length, message_index_offsets
  // Map<uint16, uint64>, message_index_length, compression String, compressed_size, uncompressed_size
  const Bytes expected = record(
      0x08, B().u64(1).u64(2).u64(3).u64(4).u32(20).u16(0).u64(50).u16(1).u64(60).u64(70).str("lz4").u64(80).u64(90));
  mcap::ChunkIndex i{1, 2, 3, 4, {{0, 50}, {1, 60}}, 70, "lz4", 80, 90};
  EXPECT_EQ(encoded(i), expected);
  const mcap::ChunkIndex back = mcap::parse_chunk_index(view(expected));
  EXPECT_EQ(back.chunk_start_offset, 3u);
  EXPECT_EQ(back.chunk_length, 4u);
  EXPECT_EQ(back.message_index_offsets, (std::map<std::uint16_t, std::uint64_t>{{0, 50}, {1, 60}}));
  EXPECT_EQ(back.message_index_length, 70u);
  EXPECT_EQ(back.compression, "lz4");
  EXPECT_EQ(back.compressed_size, 80u);
  EXPECT_EQ(back.uncompressed_size, 90u);
}

TEST(Records, AttachmentWithCrcOfThePrecedingFields) {
  // op 0x09: log_time, create_time, name String, media_type String, data uint64-prefixed, crc uint32 of
  // every preceding field
  B fields;
  fields.u64(5).u64(6).str("n").str("text/plain").u64(2).raw("hi");
  B content = fields;
  content.u32(mcap::crc32(fields.b.data(), fields.b.size()));
  const Bytes expected = record(0x09, content);
  EXPECT_EQ(encoded(mcap::Attachment{5, 6, "n", "text/plain", "hi"}), expected);
  const mcap::Attachment a = mcap::parse_attachment(view(expected));
  EXPECT_EQ(a.data, "hi");
  Bytes corrupt = expected;
  corrupt[corrupt.size() - 5] ^= 1;  // a data byte
  EXPECT_THROW(mcap::parse_attachment(view(corrupt)), mcap::FormatError);
}

TEST(Records, AttachmentIndex) {
  // op 0x0A: offset, length, log_time, create_time, data_size, name String, media_type String
  const Bytes expected = record(0x0A, B().u64(1).u64(2).u64(3).u64(4).u64(5).str("n").str("m"));
  EXPECT_EQ(encoded(mcap::AttachmentIndex{1, 2, 3, 4, 5, "n", "m"}), expected);
  EXPECT_EQ(mcap::parse_attachment_index(view(expected)).data_size, 5u);
}

TEST(Records, Statistics) {
  // op 0x0B: message_count uint64, schema_count uint16, channel_count, attachment_count, metadata_count,
  // chunk_count uint32, message_start_time, message_end_time, channel_message_counts Map<uint16, uint64>
  const Bytes expected =
      record(0x0B, B().u64(9).u16(2).u32(3).u32(4).u32(5).u32(6).u64(7).u64(8).u32(10).u16(1).u64(9));
  mcap::Statistics s{9, 2, 3, 4, 5, 6, 7, 8, {{1, 9}}};
  EXPECT_EQ(encoded(s), expected);
  const mcap::Statistics back = mcap::parse_statistics(view(expected));
  EXPECT_EQ(back.message_count, 9u);
  EXPECT_EQ(back.schema_count, 2);
  EXPECT_EQ(back.channel_count, 3u);
  EXPECT_EQ(back.attachment_count, 4u);
  EXPECT_EQ(back.metadata_count, 5u);
  EXPECT_EQ(back.chunk_count, 6u);
  EXPECT_EQ(back.message_start_time, 7u);
  EXPECT_EQ(back.message_end_time, 8u);
  EXPECT_EQ(back.channel_message_counts.at(1), 9u);
}

TEST(Records, MetadataAndItsIndex) {
  // op 0x0C: name String, metadata Map<string, string>; op 0x0D: offset, length, name String
  const Bytes expected = record(0x0C, B().str("rec").u32(4 + 1 + 4 + 1).str("k").str("v"));
  EXPECT_EQ(encoded(mcap::Metadata{"rec", {{"k", "v"}}}), expected);
  EXPECT_EQ(mcap::parse_metadata(view(expected)).metadata.at("k"), "v");
  const Bytes index = record(0x0D, B().u64(100).u64(31).str("rec"));
  EXPECT_EQ(encoded(mcap::MetadataIndex{100, 31, "rec"}), index);
  EXPECT_EQ(mcap::parse_metadata_index(view(index)).length, 31u);
}

TEST(Records, SummaryOffsetAndDataEnd) {
  // op 0x0E: group_opcode uint8, group_start uint64, group_length uint64; op 0x0F: data_section_crc uint32
  const Bytes offset = record(0x0E, B().u8(0x04).u64(1234).u64(56));
  EXPECT_EQ(encoded(mcap::SummaryOffset{0x04, 1234, 56}), offset);
  EXPECT_EQ(mcap::parse_summary_offset(view(offset)).group_start, 1234u);
  const Bytes end = record(0x0F, B().u32(0x12345678));
  EXPECT_EQ(encoded(mcap::DataEnd{0x12345678}), end);
  EXPECT_EQ(mcap::parse_data_end(view(end)).data_section_crc, 0x12345678u);
}

TEST(Records, TruncatedRecordsAreRejected) {
  Bytes schema = encoded(mcap::Schema{1, "n", "e", "d"});
  schema.pop_back();
  std::size_t at = 0;
  EXPECT_THROW(mcap::next_record(schema.data(), schema.size(), at), mcap::FormatError);
  // A length that fits but a string inside that claims more than the record holds.
  Bytes bad = record(0x03, B().u16(1).u32(100).raw("n"));
  EXPECT_THROW(mcap::parse_schema(view(bad)), mcap::FormatError);
}

TEST(Compression, RoundTrips) {
  Bytes data;
  for (int i = 0; i < 100000; ++i) data.push_back(static_cast<std::uint8_t>(i % 7));
  for (const char* c : {"zstd", "lz4"}) {
    Bytes packed, back;
    mcap::compress(c, 1, data.data(), data.size(), packed);
    EXPECT_LT(packed.size(), data.size() / 10) << c;
    mcap::decompress(c, packed, data.size(), back);
    EXPECT_EQ(back, data) << c;
    EXPECT_THROW(mcap::decompress(c, packed, data.size() + 1, back), mcap::FormatError) << c;
    // A size the file claims, far beyond any chunk, is refused before anything is allocated.
    EXPECT_THROW(mcap::decompress(c, packed, std::uint64_t{1} << 40, back), mcap::FormatError) << c;
    // The bound itself: one byte over 256 MiB is refused for its size, before the buffer is sized.
    Bytes fresh;
    try {
      mcap::decompress(c, packed, mcap::kMaxChunkBytes + 1, fresh);
      ADD_FAILURE() << c << ": a chunk over the bound decompressed";
    } catch (const mcap::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("over " + std::to_string(mcap::kMaxChunkBytes)), std::string::npos)
          << c << ": " << e.what();
    }
    EXPECT_EQ(fresh.capacity(), 0u) << c << ": nothing allocated for it";
  }
}

// ------------------------------------------------------------------------------------------------
// A whole file

Bytes read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}
std::uint64_t u64_at(const Bytes& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = v << 8 | b[at + static_cast<std::size_t>(i)];
  return v;
}

class WholeFile : public ::testing::TestWithParam<mcap::Compression> {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "mcap_test_" + std::to_string(::getpid()) + "_" +
            mcap::compression_name(GetParam()) + ".mcap";
  }
  void TearDown() override { std::remove(path_.c_str()); }

  // Two channels of one schema, 300 messages of 100 bytes, chunks of 4 KiB: several chunks, each with two
  // message indexes.
  void write() {
    mcap::WriterOptions options;
    options.compression = GetParam();
    options.chunk_size = 4096;
    mcap::Writer w;
    w.open(path_, options);
    const std::uint16_t schema = w.add_schema("a::B", "omgidl", "module a { struct B { uint32 x; }; };");
    EXPECT_EQ(schema, 1);
    EXPECT_EQ(w.add_schema("a::B", "omgidl", "module a { struct B { uint32 x; }; };"), 1);  // the same once
    const std::uint16_t c0 = w.add_channel(schema, "t/0", "cdr", {{"reliability", "RELIABLE"}});
    const std::uint16_t c1 = w.add_channel(schema, "t/1", "cdr");
    for (std::uint32_t i = 0; i < 300; ++i) {
      Bytes data(100, static_cast<std::uint8_t>(i));
      w.add_message(i % 3 == 0 ? c1 : c0, i, 1000 + i, 900 + i, data.data(), data.size());
    }
    w.add_metadata("recording", {{"lost.t/0", "0"}});
    w.add_attachment("note.txt", "text/plain", 5, 0, "hello");
    w.close();
  }
  // Reads back the 300 messages of write(), in order, whatever the reader; a StreamReader's end is returned.
  template <class R>
  mcap::StreamEnd expect_what_was_written(R& reader) {
    std::uint32_t next = 0;
    const auto check = [&](const mcap::MessageView& m) {
      EXPECT_EQ(m.fields.sequence, next);
      EXPECT_EQ(m.channel->topic, next % 3 == 0 ? "t/1" : "t/0");
      EXPECT_EQ(m.data[99], static_cast<std::uint8_t>(next));
      ++next;
      return true;
    };
    mcap::StreamEnd end;
    if constexpr (std::is_same_v<R, mcap::StreamReader>) {
      end = reader.for_each_message(check);
    } else {
      reader.for_each_message(check);
    }
    EXPECT_EQ(next, 300u);
    return end;
  }
  std::string path_;
};

TEST_P(WholeFile, LayoutAsTheSpecificationSays) {
  write();
  const Bytes f = read_file(path_);
  ASSERT_GT(f.size(), 100u);
  ASSERT_TRUE(std::equal(mcap::kMagic, mcap::kMagic + 8, f.begin()));
  ASSERT_TRUE(std::equal(mcap::kMagic, mcap::kMagic + 8, f.end() - 8));

  // The data section, record by record: Header first, then chunks each followed by their message
  // indexes, metadata and attachment outside chunks, Data End last.
  std::size_t at = 8;
  EXPECT_EQ(mcap::parse_header(mcap::next_record(f.data(), f.size(), at)).library, "mrlc mcap writer");
  std::vector<std::size_t> chunk_offsets;
  std::map<std::uint16_t, std::uint64_t> messages;
  std::size_t data_end_at = 0;
  mcap::Op previous = mcap::Op::header;
  while (data_end_at == 0) {
    const std::size_t record_at = at;
    const mcap::RecordView r = mcap::next_record(f.data(), f.size(), at);
    switch (r.op) {
      case mcap::Op::chunk: {
        chunk_offsets.push_back(record_at);
        const mcap::Chunk c = mcap::parse_chunk(r);
        EXPECT_EQ(c.compression, GetParam() == mcap::Compression::none ? "" : mcap::compression_name(GetParam()));
        Bytes records;
        mcap::decompress(c.compression, c.records, c.uncompressed_size, records);
        EXPECT_EQ(mcap::crc32(records.data(), records.size()), c.uncompressed_crc);
        std::size_t in = 0;
        std::uint64_t first = UINT64_MAX, last = 0;
        while (in < records.size()) {
          const mcap::RecordView m = mcap::next_record(records.data(), records.size(), in);
          if (m.op != mcap::Op::message) continue;
          const std::uint8_t* p;
          std::size_t n;
          const mcap::MessageFields fields = mcap::parse_message(m, p, n);
          ++messages[fields.channel_id];
          first = std::min(first, fields.log_time);
          last = std::max(last, fields.log_time);
          EXPECT_EQ(fields.publish_time + 100, fields.log_time);
          EXPECT_EQ(n, 100u);
          EXPECT_EQ(p[0], static_cast<std::uint8_t>(fields.sequence));
        }
        EXPECT_EQ(c.message_start_time, first);
        EXPECT_EQ(c.message_end_time, last);
        break;
      }
      case mcap::Op::message_index:
        EXPECT_TRUE(previous == mcap::Op::chunk || previous == mcap::Op::message_index);
        break;
      case mcap::Op::data_end:
        data_end_at = record_at;
        break;
      case mcap::Op::metadata:
      case mcap::Op::attachment:
        break;
      default:
        ADD_FAILURE() << "unexpected record " << int(r.op) << " in the data section";
        break;
    }
    previous = r.op;
  }
  EXPECT_GE(chunk_offsets.size(), 5u);
  EXPECT_EQ(messages[0], 200u);
  EXPECT_EQ(messages[1], 100u);
  // Data End: the CRC of every byte before it, the leading magic included.
  std::size_t end_at = data_end_at;
  const mcap::DataEnd data_end = mcap::parse_data_end(mcap::next_record(f.data(), f.size(), end_at));
  EXPECT_EQ(data_end.data_section_crc, mcap::crc32(f.data(), data_end_at));

  // Footer: 29 bytes before the trailing magic; its CRC covers summary start .. its own offset field.
  const std::size_t footer_at = f.size() - 8 - 29;
  std::size_t footer_end = footer_at;
  const mcap::Footer footer = mcap::parse_footer(mcap::next_record(f.data(), f.size(), footer_end));
  EXPECT_EQ(footer.summary_start, end_at);  // the summary follows Data End
  EXPECT_EQ(footer.summary_crc, mcap::crc32(f.data() + footer.summary_start, footer_at + 25 - footer.summary_start));

  // The summary section: grouped by opcode, each group once, in the writer's order.
  std::vector<mcap::Op> groups;
  std::map<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>> group_places;
  std::vector<mcap::ChunkIndex> chunk_indexes;
  mcap::Statistics statistics;
  at = footer.summary_start;
  while (at < footer.summary_offset_start) {
    const std::size_t record_at = at;
    const mcap::RecordView r = mcap::next_record(f.data(), f.size(), at);
    if (groups.empty() || groups.back() != r.op) {
      groups.push_back(r.op);
      group_places[static_cast<std::uint8_t>(r.op)].first = record_at;
    }
    group_places[static_cast<std::uint8_t>(r.op)].second = at - group_places[static_cast<std::uint8_t>(r.op)].first;
    if (r.op == mcap::Op::chunk_index) chunk_indexes.push_back(mcap::parse_chunk_index(r));
    if (r.op == mcap::Op::statistics) statistics = mcap::parse_statistics(r);
  }
  EXPECT_EQ(groups,
            (std::vector<mcap::Op>{mcap::Op::schema, mcap::Op::channel, mcap::Op::statistics, mcap::Op::chunk_index,
                                   mcap::Op::attachment_index, mcap::Op::metadata_index}));
  // Summary Offsets: one per group, pointing at it.
  std::size_t offsets_seen = 0;
  while (at < footer_at) {
    const mcap::SummaryOffset o = mcap::parse_summary_offset(mcap::next_record(f.data(), f.size(), at));
    ASSERT_TRUE(group_places.count(o.group_opcode)) << int(o.group_opcode);
    EXPECT_EQ(o.group_start, group_places[o.group_opcode].first);
    EXPECT_EQ(o.group_length, group_places[o.group_opcode].second);
    ++offsets_seen;
  }
  EXPECT_EQ(offsets_seen, groups.size());

  // Chunk indexes: one per chunk, each pointing at its chunk and at its message indexes.
  ASSERT_EQ(chunk_indexes.size(), chunk_offsets.size());
  for (std::size_t i = 0; i < chunk_indexes.size(); ++i) {
    const mcap::ChunkIndex& ci = chunk_indexes[i];
    EXPECT_EQ(ci.chunk_start_offset, chunk_offsets[i]);
    EXPECT_EQ(f[ci.chunk_start_offset], 0x06);
    EXPECT_EQ(ci.chunk_length, 9 + u64_at(f, ci.chunk_start_offset + 1));
    std::uint64_t index_bytes = 0;
    for (const auto& [channel, offset] : ci.message_index_offsets) {
      std::size_t mi_at = offset;
      const mcap::MessageIndex mi = mcap::parse_message_index(mcap::next_record(f.data(), f.size(), mi_at));
      EXPECT_EQ(mi.channel_id, channel);
      index_bytes += mi_at - offset;
      // Each entry's offset is a Message record of that channel, inside the uncompressed chunk.
      std::size_t chunk_at = ci.chunk_start_offset;
      const mcap::Chunk c = mcap::parse_chunk(mcap::next_record(f.data(), f.size(), chunk_at));
      Bytes records;
      mcap::decompress(c.compression, c.records, c.uncompressed_size, records);
      for (const auto& [time, in_chunk] : mi.records) {
        std::size_t m_at = in_chunk;
        const mcap::RecordView m = mcap::next_record(records.data(), records.size(), m_at);
        ASSERT_EQ(m.op, mcap::Op::message);
        const std::uint8_t* p;
        std::size_t n;
        const mcap::MessageFields fields = mcap::parse_message(m, p, n);
        EXPECT_EQ(fields.channel_id, channel);
        EXPECT_EQ(fields.log_time, time);
      }
    }
    EXPECT_EQ(ci.message_index_offsets.begin()->second, ci.chunk_start_offset + ci.chunk_length);
    EXPECT_EQ(ci.message_index_length, index_bytes);
  }
  EXPECT_EQ(statistics.message_count, 300u);
  EXPECT_EQ(statistics.schema_count, 1);
  EXPECT_EQ(statistics.channel_count, 2u);
  EXPECT_EQ(statistics.attachment_count, 1u);
  EXPECT_EQ(statistics.metadata_count, 1u);
  EXPECT_EQ(statistics.chunk_count, chunk_offsets.size());
  EXPECT_EQ(statistics.message_start_time, 1000u);
  EXPECT_EQ(statistics.message_end_time, 1299u);
  EXPECT_EQ(statistics.channel_message_counts, (std::map<std::uint16_t, std::uint64_t>{{0, 200}, {1, 100}}));
}

TEST_P(WholeFile, ReaderGivesBackWhatWasWritten) {
  write();
  mcap::Reader r;
  r.open(path_);
  const mcap::Summary& s = r.summary();
  ASSERT_EQ(s.schemas.size(), 1u);
  EXPECT_EQ(s.schemas.at(1).name, "a::B");
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.channels.at(0).metadata.at("reliability"), "RELIABLE");
  EXPECT_TRUE(s.has_statistics);
  EXPECT_EQ(r.metadata("recording").at(0).metadata.at("lost.t/0"), "0");
  EXPECT_EQ(r.attachments("note.txt").at(0).data, "hello");
  expect_what_was_written(r);
}

TEST_P(WholeFile, ACorruptChunkOrSummaryIsRefused) {
  write();
  Bytes f = read_file(path_);
  mcap::Reader good;
  good.open(path_);
  const mcap::ChunkIndex ci = good.summary().chunk_indexes.at(1);
  {  // flip a byte inside the second chunk's records: its CRC (or decompression) fails
    Bytes bad = f;
    bad[ci.chunk_start_offset + ci.chunk_length - 3] ^= 0x40;
    std::ofstream(path_, std::ios::binary)
        .write(reinterpret_cast<const char*>(bad.data()), static_cast<std::streamsize>(bad.size()));
    mcap::Reader r;
    r.open(path_);
    EXPECT_THROW(r.for_each_message([](const mcap::MessageView&) { return true; }), mcap::FormatError);
  }
  {  // a byte of the summary: the footer's CRC no longer matches
    Bytes bad = f;
    bad[f.size() - 8 - 29 - 20] ^= 0x01;
    std::ofstream(path_, std::ios::binary)
        .write(reinterpret_cast<const char*>(bad.data()), static_cast<std::streamsize>(bad.size()));
    mcap::Reader r;
    EXPECT_THROW(r.open(path_), mcap::FormatError);
  }
  {  // cut short, as an interrupted recording: no footer
    std::ofstream(path_, std::ios::binary)
        .write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size() / 2));
    mcap::Reader r;
    EXPECT_THROW(r.open(path_), mcap::FormatError);
  }
}

TEST_P(WholeFile, StreamReaderReadsAClosedFileToDataEnd) {
  write();
  mcap::StreamReader r(path_);
  EXPECT_EQ(r.header().library, "mrlc mcap writer");
  const mcap::StreamEnd end = expect_what_was_written(r);
  EXPECT_TRUE(end.complete);
  EXPECT_EQ(end.cut, "");
  EXPECT_EQ(end.messages, 300u);
  EXPECT_EQ(r.schemas().at(1).name, "a::B");
  EXPECT_EQ(r.channels().size(), 2u);
}

// A recording killed mid-way: cut at every length, it hands out exactly the messages of the chunks that lie
// whole before the cut, in order, and says where it stopped.
TEST_P(WholeFile, StreamReaderReadsACutFileUpToTheCut) {
  write();
  const Bytes f = read_file(path_);
  mcap::Reader indexed;
  indexed.open(path_);
  const std::vector<mcap::ChunkIndex> chunks = indexed.summary().chunk_indexes;
  ASSERT_GE(chunks.size(), 3u);
  const std::string cut_path = path_ + ".cut";
  std::size_t checked = 0;
  const std::uint64_t data_end =
      mcap::StreamReader(path_).for_each_message([](const auto&) { return true; }).read_bytes;
  std::ofstream(cut_path, std::ios::binary).write(reinterpret_cast<const char*>(f.data()), 8 + 9);
  EXPECT_THROW(mcap::StreamReader{cut_path}, mcap::FormatError);  // cut inside the Header: nothing to read
  for (std::size_t size = chunks[0].chunk_start_offset; size < f.size(); size += 97) {
    std::ofstream(cut_path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(size));
    // The chunks that lie whole before the cut; message i has log time 1000 + i, so a chunk holds
    // end - start + 1 of them.
    std::uint64_t expected = 0, whole_until = 0;
    for (const mcap::ChunkIndex& c : chunks) {
      if (c.chunk_start_offset + c.chunk_length > size) break;
      expected += c.message_end_time - c.message_start_time + 1;
      whole_until = c.chunk_start_offset + c.chunk_length;
    }
    std::uint32_t next = 0;
    mcap::StreamReader r(cut_path);
    const mcap::StreamEnd end = r.for_each_message([&](const mcap::MessageView& m) {
      EXPECT_EQ(m.fields.sequence, next);
      EXPECT_EQ(m.data[0], static_cast<std::uint8_t>(next));
      ++next;
      return true;
    });
    const bool whole_data_section = size >= data_end + 1 + 8 + 4;  // the Data End record is there
    EXPECT_EQ(end.complete, whole_data_section) << size;
    EXPECT_EQ(end.cut.empty(), whole_data_section) << size;
    EXPECT_LE(end.read_bytes, size);
    EXPECT_GE(end.read_bytes, whole_until) << size;
    EXPECT_EQ(end.messages, expected) << size;  // every message of a whole chunk, none of a cut one
    EXPECT_EQ(next, expected);
    ++checked;
  }
  EXPECT_GT(checked, 10u);
  std::remove(cut_path.c_str());
}

TEST_P(WholeFile, StreamReaderStopsBeforeACorruptChunk) {
  write();
  Bytes f = read_file(path_);
  mcap::Reader good;
  good.open(path_);
  const mcap::ChunkIndex second = good.summary().chunk_indexes.at(1);
  std::uint64_t in_first = 0;
  good.for_each_message([&](const mcap::MessageView& m) {
    in_first += m.fields.log_time <= good.summary().chunk_indexes.at(0).message_end_time ? 1 : 0;
    return true;
  });
  f[second.chunk_start_offset + second.chunk_length - 3] ^= 0x40;
  std::ofstream(path_, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
  mcap::StreamReader r(path_);
  const mcap::StreamEnd end = r.for_each_message([](const mcap::MessageView&) { return true; });
  EXPECT_FALSE(end.complete);
  EXPECT_EQ(end.messages, in_first);  // the first chunk's, none of the second's or later
  EXPECT_EQ(end.read_bytes, second.chunk_start_offset);
  EXPECT_NE(end.cut.find("offset " + std::to_string(second.chunk_start_offset)), std::string::npos) << end.cut;
}

TEST_P(WholeFile, RecordingReaderReadsAClosedFileThroughItsSummaryAndACutOneFromTheStart) {
  write();
  mcap::RecordingReader whole;
  whole.open(path_);
  EXPECT_EQ(whole.cut(), "");
  EXPECT_EQ(whole.summary().statistics.message_count, 300u);
  EXPECT_EQ(whole.attachments("note.txt").size(), 1u);

  const Bytes f = read_file(path_);
  mcap::Reader indexed;
  indexed.open(path_);
  const mcap::ChunkIndex third = indexed.summary().chunk_indexes.at(2);
  std::ofstream(path_, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(third.chunk_start_offset + 10));
  mcap::RecordingReader cut;
  cut.open(path_);
  EXPECT_NE(cut.cut().find("read from the start: a record cut short"), std::string::npos) << cut.cut();
  const mcap::Summary& s = cut.summary();
  const std::uint64_t before_third = third.message_start_time - 1000;  // message i has log time 1000 + i
  EXPECT_EQ(s.statistics.message_count, before_third);
  EXPECT_EQ(s.statistics.message_start_time, 1000u);
  EXPECT_EQ(s.statistics.message_end_time, 1000 + before_third - 1);
  EXPECT_EQ(s.statistics.channel_message_counts.at(0) + s.statistics.channel_message_counts.at(1), before_third);
  EXPECT_EQ(s.channels.at(0).topic, "t/0");
  EXPECT_EQ(s.schemas.at(1).name, "a::B");
  EXPECT_TRUE(cut.attachments("note.txt").empty());
  for (int pass = 0; pass < 2; ++pass) {  // play --loop reads it again
    std::uint64_t n = 0;
    cut.for_each_message([&](const mcap::MessageView& m) {
      EXPECT_EQ(m.fields.sequence, n);
      ++n;
      return true;
    });
    EXPECT_EQ(n, before_third);
  }
}

// A recording that carries over part of an earlier one: the chunks copied as they are (no recompression),
// the one that defines the schemas and channels message by message. The copy reads back the same messages,
// its summary counts them, and Foxglove's layout holds (indexes point at the chunks).
TEST_P(WholeFile, CopiedChunksReadBackAsTheOriginal) {
  write();
  const std::string copy_path = path_ + ".copy";
  mcap::Writer w;
  mcap::WriterOptions options;
  options.compression = GetParam();
  w.open(copy_path, options);
  const std::uint16_t schema = w.add_schema("a::B", "omgidl", "module a { struct B { uint32 x; }; };");
  ASSERT_EQ(w.add_channel(schema, "t/0", "cdr", {{"reliability", "RELIABLE"}}), 0);
  ASSERT_EQ(w.add_channel(schema, "t/1", "cdr"), 1);
  w.flush();
  std::size_t copied = 0, by_message = 0;
  mcap::StreamReader r(path_);
  r.for_each_chunk([&](const mcap::StreamReader::ChunkView& c) {
    if (c.chunk == nullptr || c.defines) {
      if (c.chunk != nullptr) {
        EXPECT_THROW(w.copy_chunk(*c.chunk, *c.records), std::invalid_argument);
      }
      for (const mcap::MessageView& m : c.messages) {
        w.add_message(m.fields.channel_id, m.fields.sequence, m.fields.log_time, m.fields.publish_time, m.data, m.size);
        ++by_message;
      }
    } else {
      w.copy_chunk(*c.chunk, *c.records);
      ++copied;
    }
    return true;
  });
  w.close();
  EXPECT_GE(copied, 2u);
  EXPECT_GT(by_message, 0u);

  mcap::Reader back;
  back.open(copy_path);
  EXPECT_EQ(back.summary().statistics.message_count, 300u);
  EXPECT_EQ(back.summary().statistics.channel_message_counts.at(1), 100u);  // every third message
  EXPECT_EQ(back.summary().statistics.message_start_time, 1000u);
  EXPECT_EQ(back.summary().statistics.message_end_time, 1299u);
  expect_what_was_written(back);
  // The copied chunks' message indexes: each points at a message record of its channel in the chunk.
  const Bytes f = read_file(copy_path);
  for (const mcap::ChunkIndex& ci : back.summary().chunk_indexes) {
    for (const auto& [channel, offset] : ci.message_index_offsets) {
      EXPECT_EQ(f[offset], 0x07);  // a Message Index record
      EXPECT_EQ(f[offset + 9] | f[offset + 10] << 8, channel);
    }
  }
  mcap::Writer other;  // a file without those channels refuses the chunk
  other.open(copy_path + ".other", options);
  mcap::StreamReader again(path_);
  again.for_each_chunk([&](const mcap::StreamReader::ChunkView& c) {
    if (c.chunk != nullptr && !c.defines) {
      EXPECT_THROW(other.copy_chunk(*c.chunk, *c.records), std::invalid_argument);
    }
    return true;
  });
  other.close();
  std::remove(copy_path.c_str());
  std::remove((copy_path + ".other").c_str());
}

INSTANTIATE_TEST_SUITE_P(Compressions, WholeFile,
                         ::testing::Values(mcap::Compression::none, mcap::Compression::zstd, mcap::Compression::lz4),
                         [](const auto& param_info) { return std::string(mcap::compression_name(param_info.param)); });

TEST(Writer, EmptyFileIsValid) {
  const std::string path = ::testing::TempDir() + "mcap_test_empty_" + std::to_string(::getpid()) + ".mcap";
  {
    mcap::Writer w;
    w.open(path);
    w.close();
  }
  mcap::Reader r;
  r.open(path);
  EXPECT_EQ(r.summary().statistics.message_count, 0u);
  EXPECT_TRUE(r.summary().chunk_indexes.empty());
  std::remove(path.c_str());
}

}  // namespace
