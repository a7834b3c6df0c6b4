// The IIO ADC transport against a directory tree laid out like
// /sys/bus/iio/devices (and a FIFO standing in for /dev/iio:deviceN): device
// lookup by index and by name, scale and offset, polled reads, the buffered
// scan layout, and the errors that name what is wrong.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "dentibot/drivers/iio_adc.h"
#include "manual_clock.h"

using namespace dentibot;
using drivers::IioAdc;
using drivers::IioAdcConfig;

namespace {

namespace fs = std::filesystem;

struct SysfsTree {
  fs::path root;
  SysfsTree() {
    char tmpl[] = "/tmp/dentibot-iio-XXXXXX";
    root = mkdtemp(tmpl);
    fs::create_directories(root / "sys" / "iio:device0");
    fs::create_directories(root / "sys" / "iio:device3" / "scan_elements");
    fs::create_directories(root / "sys" / "iio:device3" / "buffer");
    fs::create_directories(root / "dev");
    put("sys/iio:device0/name", "other-adc\n");
    put("sys/iio:device3/name", "ads7828\n");
    put("sys/iio:device3/in_voltage_scale", "0.610351562\n");  // mV per count: 2.5 V / 4096
    for (int i = 0; i < 8; ++i) {
      put("sys/iio:device3/in_voltage" + std::to_string(i) + "_raw", std::to_string(100 * (i + 1)) + "\n");
      put("sys/iio:device3/scan_elements/in_voltage" + std::to_string(i) + "_en", "0\n");
      put("sys/iio:device3/scan_elements/in_voltage" + std::to_string(i) + "_index", std::to_string(i) + "\n");
      put("sys/iio:device3/scan_elements/in_voltage" + std::to_string(i) + "_type", "be:u12/16>>4\n");
    }
    put("sys/iio:device3/buffer/length", "0\n");
    put("sys/iio:device3/buffer/enable", "0\n");
  }
  ~SysfsTree() { fs::remove_all(root); }
  void put(const std::string& rel, const std::string& text) const { std::ofstream(root / rel) << text; }
  std::string get(const std::string& rel) const {
    std::ifstream in(root / rel);
    std::string s;
    std::getline(in, s);
    return s;
  }
  IioAdcConfig config(const char* device) const {
    IioAdcConfig c;
    EXPECT_TRUE(drivers::setIioText(c.sysfs_root, (root / "sys").c_str()));
    EXPECT_TRUE(drivers::setIioText(c.dev_root, (root / "dev").c_str()));
    std::strncpy(c.device.data(), device, c.device.size() - 1);
    return c;
  }
};

}  // namespace

TEST(IioScanType, ParsesTheSysfsTypeStrings) {
  drivers::IioScanType t;
  ASSERT_TRUE(drivers::parseIioScanType("le:s12/16>>4", t));
  EXPECT_FALSE(t.big_endian);
  EXPECT_TRUE(t.is_signed);
  EXPECT_EQ(t.bits, 12);
  EXPECT_EQ(t.storage_bits, 16);
  EXPECT_EQ(t.shift, 4);
  ASSERT_TRUE(drivers::parseIioScanType("be:u24/32X2>>0", t));
  EXPECT_EQ(t.repeat, 2);
  for (const char* bad : {"", "xe:s12/16>>4", "le:q12/16>>4", "le:s12/12>>4", "le:s17/16>>0", "le:s12/16>>8",
                          "le:s12/16", "le:s12/16>>4junk"}) {
    EXPECT_FALSE(drivers::parseIioScanType(bad, t)) << bad;
  }
  // Decoding: 0xABC0 big-endian, 12 bits shifted by 4 -> 0xABC; signed -> 0xABC - 4096.
  const std::uint8_t be[2] = {0xAB, 0xC0};
  ASSERT_TRUE(drivers::parseIioScanType("be:u12/16>>4", t));
  EXPECT_EQ(drivers::decodeIioElement(t, be), 0xABC);
  ASSERT_TRUE(drivers::parseIioScanType("be:s12/16>>4", t));
  EXPECT_EQ(drivers::decodeIioElement(t, be), 0xABC - 4096);
  const std::uint8_t le[4] = {0x01, 0x00, 0x80, 0x00};
  ASSERT_TRUE(drivers::parseIioScanType("le:s24/32>>0", t));
  EXPECT_EQ(drivers::decodeIioElement(t, le), 0x800001 - (1 << 24));
}

TEST(IioAdc, ReadsTheConfiguredChannelsPolledByNameOrIndex) {
  SysfsTree tree;
  test_support::ManualClock clock;
  clock.t = 123;
  for (const char* device : {"ads7828", "3", "iio:device3"}) {
    IioAdcConfig cfg = tree.config(device);
    cfg.channels = {2, 3, 4, 5, 6, 7};
    IioAdc adc(clock);
    char err[256] = {};
    ASSERT_TRUE(adc.open(cfg, err, sizeof err)) << device << ": " << err;
    hal::AdcSample s;
    ASSERT_TRUE(adc.read(s));
    EXPECT_EQ(s.counts[0], 300);
    EXPECT_EQ(s.counts[5], 800);
    EXPECT_NEAR(s.volts_per_count, 0.610351562e-3, 1e-15);
    EXPECT_EQ(s.offset, 0);
    EXPECT_EQ(s.health.status, hal::DeviceStatus::kOk);
    EXPECT_EQ(s.health.stamp_ns, 123);
  }
  // A new conversion is read on the next sample.
  IioAdc adc(clock);
  char err[256] = {};
  ASSERT_TRUE(adc.open(tree.config("ads7828"), err, sizeof err));
  tree.put("sys/iio:device3/in_voltage0_raw", "4095\n");
  hal::AdcSample s;
  ASSERT_TRUE(adc.read(s));
  EXPECT_EQ(s.counts[0], 4095);
  tree.put("sys/iio:device3/in_voltage1_raw", "12abc\n");
  EXPECT_FALSE(adc.read(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kInvalid);
}

TEST(IioAdc, FailsNamingTheDeviceOrFileAndTheReason) {
  SysfsTree tree;
  test_support::ManualClock clock;
  IioAdc adc(clock);
  char err[256] = {};
  EXPECT_FALSE(adc.open(tree.config("no-such-adc"), err, sizeof err));
  EXPECT_NE(std::strstr(err, "no device named no-such-adc"), nullptr) << err;
  EXPECT_FALSE(adc.open(tree.config("7"), err, sizeof err));
  EXPECT_NE(std::strstr(err, "iio:device7/in_voltage_scale"), nullptr) << err;
  tree.put("sys/iio:device3/in_voltage4_scale", "1.25\n");
  EXPECT_FALSE(adc.open(tree.config("3"), err, sizeof err));
  EXPECT_NE(std::strstr(err, "different scales"), nullptr) << err;
  std::filesystem::remove(tree.root / "sys/iio:device3/in_voltage4_scale");
  tree.put("sys/iio:device3/in_voltage_scale", "nan\n");
  EXPECT_FALSE(adc.open(tree.config("3"), err, sizeof err));
  EXPECT_NE(std::strstr(err, "not a positive number"), nullptr) << err;
}

TEST(IioAdc, BufferedScansAreEnabledLaidOutAndDecoded) {
  SysfsTree tree;
  ASSERT_EQ(mkfifo((tree.root / "dev/iio:device3").c_str(), 0600), 0);
  // Channel 5 stored first (index 0) as a 32-bit element: the layout follows the indices.
  tree.put("sys/iio:device3/scan_elements/in_voltage5_index", "0\n");
  tree.put("sys/iio:device3/scan_elements/in_voltage5_type", "le:s24/32>>0\n");
  tree.put("sys/iio:device3/scan_elements/in_voltage0_index", "5\n");
  test_support::ManualClock clock;
  IioAdcConfig cfg = tree.config("ads7828");
  cfg.buffered = true;
  cfg.buffer_length = 32;
  // Hold the FIFO's write end open so that the reader's open does not block.
  const int wfd = open((tree.root / "dev/iio:device3").c_str(), O_RDWR);
  ASSERT_GE(wfd, 0);
  IioAdc adc(clock);
  char err[256] = {};
  ASSERT_TRUE(adc.open(cfg, err, sizeof err)) << err;
  EXPECT_EQ(tree.get("sys/iio:device3/buffer/enable"), "1");
  EXPECT_EQ(tree.get("sys/iio:device3/buffer/length"), "32");
  EXPECT_EQ(tree.get("sys/iio:device3/scan_elements/in_voltage2_en"), "1");
  EXPECT_EQ(tree.get("sys/iio:device3/scan_elements/in_voltage6_en"), "0");
  hal::AdcSample s;
  EXPECT_FALSE(adc.read(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kNotStarted);
  // Scan: [ch5: 4 bytes][ch1][ch2][ch3][ch4][ch0] each 2 bytes big-endian <<4 = 14 bytes, padded to 16.
  const auto scan = [](std::int32_t c5, int base) {
    std::uint8_t b[16] = {};
    std::memcpy(b, &c5, 4);  // little-endian host
    for (int k = 0; k < 5; ++k) {
      const int v = (base + k) << 4;
      b[4 + 2 * k] = static_cast<std::uint8_t>(v >> 8);
      b[5 + 2 * k] = static_cast<std::uint8_t>(v & 0xFF);
    }
    return std::string(reinterpret_cast<char*>(b), 16);
  };
  std::string two = scan(-5, 1000) + scan(-7, 2000);
  ASSERT_EQ(write(wfd, two.data(), two.size()), 32);
  clock.t = 55;
  ASSERT_TRUE(adc.read(s));
  EXPECT_EQ(s.counts[5], -7);      // the latest scan
  EXPECT_EQ(s.counts[1], 2000);    // index 1
  EXPECT_EQ(s.counts[4], 2003);
  EXPECT_EQ(s.counts[0], 2004);    // index 5, last
  EXPECT_EQ(s.health.stamp_ns, 55);
  // Half a scan is kept until the rest arrives.
  const std::string next = scan(9, 3000);
  ASSERT_EQ(write(wfd, next.data(), 7), 7);
  EXPECT_FALSE(adc.read(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kNoData);
  ASSERT_EQ(write(wfd, next.data() + 7, 9), 9);
  ASSERT_TRUE(adc.read(s));
  EXPECT_EQ(s.counts[5], 9);
  // A full buffer (32 scans waiting: the kernel dropped what came after):
  // the newest of them may be seconds old; nothing is delivered, and the
  // next read takes fresh scans.
  std::string full;
  for (int k = 0; k < 32; ++k) full += scan(100 + k, 1000);
  ASSERT_EQ(write(wfd, full.data(), full.size()), static_cast<ssize_t>(full.size()));
  clock.t = 77;
  EXPECT_FALSE(adc.read(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kNoData);
  EXPECT_EQ(s.health.stamp_ns, 55);  // the last delivered sample's
  EXPECT_EQ(adc.fullBuffers(), 1u);
  const std::string fresh = scan(42, 1500);
  ASSERT_EQ(write(wfd, fresh.data(), fresh.size()), 16);
  ASSERT_TRUE(adc.read(s));
  EXPECT_EQ(s.counts[5], 42);
  EXPECT_EQ(s.health.stamp_ns, 77);
  adc.close();
  EXPECT_EQ(tree.get("sys/iio:device3/buffer/enable"), "0");
  close(wfd);
}
