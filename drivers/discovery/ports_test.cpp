#include "drivers/discovery/ports.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace windlog::discovery {
namespace {

PortInfo usb(const char* path, std::uint16_t vid, std::uint16_t pid, const char* by_id = "") {
  PortInfo p;
  p.path = path;
  p.by_id = by_id;
  p.usb = true;
  p.usb_id = VidPid{vid, pid};
  p.description = "test adapter";
  return p;
}

PortInfo builtin(const char* path) {
  PortInfo p;
  p.path = path;
  p.description = "16550A";
  return p;
}

TEST(SelectAutoPort, TheOnlyKnownAdapterWinsOverOtherUsbPorts) {
  const std::vector<PortInfo> ports{builtin("/dev/ttyS0"), usb("/dev/ttyACM0", 0x2341, 0x0043),
                                    usb("/dev/ttyUSB0", 0x10c4, 0xea60, "/dev/serial/by-id/cp")};
  auto p = select_auto_port(ports, default_meter_adapters());
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->path, "/dev/ttyUSB0");
  EXPECT_EQ(stable_path(*p), "/dev/serial/by-id/cp");
}

TEST(SelectAutoPort, EveryDefaultChipIsKnown) {
  for (const char* id : {"0403:6001", "067b:2303", "1a86:7523", "10c4:ea60"}) {
    const auto v = *parse_vid_pid(id);
    const std::vector<PortInfo> ports{usb("/dev/ttyACM0", 0x2341, 0x0043),
                                      usb("/dev/ttyUSB3", v.vid, v.pid)};
    auto p = select_auto_port(ports, default_meter_adapters());
    ASSERT_TRUE(p) << id;
    EXPECT_EQ(p->path, "/dev/ttyUSB3") << id;
  }
}

TEST(SelectAutoPort, FallsBackToTheOnlyUsbPort) {
  const std::vector<PortInfo> ports{builtin("/dev/ttyS0"), usb("/dev/ttyACM0", 0x2341, 0x0043)};
  auto p = select_auto_port(ports, default_meter_adapters());
  ASSERT_TRUE(p);
  EXPECT_EQ(p->path, "/dev/ttyACM0");
  EXPECT_EQ(stable_path(*p), "/dev/ttyACM0");
}

TEST(SelectAutoPort, TwoKnownAdaptersAreAmbiguousAndListed) {
  const std::vector<PortInfo> ports{usb("/dev/ttyUSB0", 0x0403, 0x6001),
                                    usb("/dev/ttyUSB1", 0x1a86, 0x7523)};
  auto p = select_auto_port(ports, default_meter_adapters());
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, DiscoveryErrc::kAmbiguous);
  EXPECT_EQ(p.error().candidates.size(), 2u);
  EXPECT_NE(p.error().message.find("/dev/ttyUSB0"), std::string::npos);
  EXPECT_NE(p.error().message.find("/dev/ttyUSB1"), std::string::npos);
}

TEST(SelectAutoPort, TwoUnknownUsbPortsAreAmbiguous) {
  const std::vector<PortInfo> ports{usb("/dev/ttyACM0", 0x2341, 0x0043),
                                    usb("/dev/ttyACM1", 0x2341, 0x0044)};
  auto p = select_auto_port(ports, default_meter_adapters());
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, DiscoveryErrc::kAmbiguous);
}

TEST(SelectAutoPort, ConfigurableListChangesTheChoice) {
  const std::vector<PortInfo> ports{usb("/dev/ttyUSB0", 0x0403, 0x6001),
                                    usb("/dev/ttyACM0", 0x2341, 0x0043)};
  const std::vector<VidPid> mine{*parse_vid_pid("2341:0043")};
  auto p = select_auto_port(ports, mine);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->path, "/dev/ttyACM0");
}

TEST(SelectAutoPort, NoUsbPortIsAClearError) {
  const std::vector<PortInfo> ports{builtin("/dev/ttyS0"), builtin("/dev/ttyS1")};
  auto p = select_auto_port(ports, default_meter_adapters());
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, DiscoveryErrc::kNoPort);
  EXPECT_NE(p.error().message.find("no USB serial port"), std::string::npos);
  EXPECT_NE(p.error().message.find("/dev/ttyS1"), std::string::npos);
  EXPECT_FALSE(select_auto_port({}, default_meter_adapters()));
}

TEST(VidPidParse, AcceptsHexRejectsJunk) {
  EXPECT_EQ(parse_vid_pid("10C4:EA60"), (VidPid{0x10c4, 0xea60}));
  EXPECT_EQ(parse_vid_pid("10c4:ea60")->str(), "10c4:ea60");
  EXPECT_FALSE(parse_vid_pid("10c4ea60"));
  EXPECT_FALSE(parse_vid_pid("10c4:ea6g"));
  EXPECT_FALSE(parse_vid_pid("10c45:ea60"));
  auto list = parse_vid_pid_list("0403:6001,1a86:7523");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->size(), 2u);
  EXPECT_FALSE(parse_vid_pid_list("0403:6001,"));
  EXPECT_FALSE(parse_vid_pid_list(""));
}

TEST(ListPorts, EnumeratesWithoutFailing) {
  // Hardware-independent: whatever the machine has, enumeration succeeds and every entry
  // has a path; by-id resolution against an empty directory leaves by_id empty.
  const auto dir = std::filesystem::temp_directory_path() / "windlog-by-id-empty";
  std::filesystem::create_directories(dir);
  auto ports = list_ports(dir.string());
  ASSERT_TRUE(ports) << ports.error().message;
  for (const auto& p : *ports) {
    EXPECT_FALSE(p.path.empty());
    EXPECT_TRUE(p.by_id.empty());
  }
}

}  // namespace
}  // namespace windlog::discovery
