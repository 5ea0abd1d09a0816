// SPDX-License-Identifier: MIT
/// @file Readers of detection ground truth and predictions: YOLO label folders, Pascal VOC XML
/// (the small XML reader included), COCO JSON data sets and results; located errors.
#include <doctest/doctest.h>

#include "geotrack/io/coco.hpp"
#include "geotrack/io/detection_sets.hpp"
#include "geotrack/io/voc.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("YOLO label folder: sizes per image and classes.txt skipped") {
  test::TempDir dir;
  io::write_file_atomic(dir / "a.txt", "0 0.5 0.5 0.1 0.2\n1 0.25 0.25 0.05 0.05 0.7\n");
  io::write_file_atomic(dir / "b.txt", "");
  io::write_file_atomic(dir / "classes.txt", "car\nbus\n");
  const auto set = io::read_yolo_folder(dir.path(), io::ImageSize{1000, 500});
  REQUIRE(set.images.size() == 2);
  const auto& a = set.images.at("a");
  REQUIRE(a.boxes.size() == 2);
  CHECK(a.boxes[0].box == Box{500, 250, 100, 100});
  CHECK(a.boxes[0].score == 1.0);
  CHECK(a.boxes[1].class_id == 1);
  CHECK(a.boxes[1].score == 0.7);
  CHECK(set.images.at("b").boxes.empty());
  CHECK(set.box_count() == 2);
  CHECK_THROWS_WITH_AS((void)io::read_yolo_folder(dir.path(), io::ImageSize{}), doctest::Contains("image size unknown"),
                       Error);
  CHECK_THROWS_AS((void)io::read_yolo_folder(dir / "missing", io::ImageSize{1, 1}), Error);
}

TEST_CASE("YOLO label folder on the Songdo scenes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.txt");
  const auto set = io::read_yolo_folder(test::data_path("songdo-scenes"), io::ImageSize{3840, 2160});
  REQUIRE(set.images.size() == 3);
  CHECK(set.images.at("00003").boxes.size() == 69);
  CHECK(set.images.at("00972").boxes.size() == 84);
  CHECK(set.images.at("03936").boxes.size() == 46);
  CHECK(set.images.at("00003").boxes[0].box.cx == doctest::Approx(0.962075 * 3840));
}

TEST_CASE("Pascal VOC objects with scores entities comments and CDATA") {
  test::TempDir dir;
  io::write_file_atomic(dir / "img1.xml", R"(<?xml version="1.0" encoding="utf-8"?>
<!-- written by a labelling tool -->
<annotation verified="yes">
  <folder>images</folder>
  <filename>img1.jpg</filename>
  <size><width>3840</width><height>2160</height><depth>3</depth></size>
  <segmented/>
  <object>
    <name>car</name><pose>Unspecified</pose><truncated>0</truncated><difficult>0</difficult>
    <bndbox><xmin>10</xmin><ymin>20</ymin><xmax>50</xmax><ymax>40.5</ymax></bndbox>
  </object>
  <object>
    <name><![CDATA[truck]]></name><difficult>1</difficult>
    <bndbox attr='a > b'><xmin>100</xmin><ymin>100</ymin><xmax>200</xmax><ymax>150</ymax></bndbox>
    <score>0.8</score>
  </object>
  <object><name>3</name><bndbox><xmin>0</xmin><ymin>0</ymin><xmax>4</xmax><ymax>4</ymax></bndbox><confidence>0.25</confidence></object>
</annotation>
)");
  const auto im = io::read_voc_file(dir / "img1.xml");
  CHECK(im.name == "img1");
  CHECK(im.width == 3840);
  CHECK(im.height == 2160);
  REQUIRE(im.boxes.size() == 3);
  CHECK(im.boxes[0].box == Box{30, 30.25, 40, 20.5});
  CHECK(im.boxes[0].class_id == 0);
  CHECK(im.boxes[1].class_id == 2);
  CHECK(im.boxes[1].score == 0.8);
  CHECK(im.boxes[2].class_id == 3);
  CHECK(im.boxes[2].score == 0.25);
  CHECK(io::read_voc_file(dir / "img1.xml", {.skip_difficult = true}).boxes.size() == 2);
  const auto set = io::read_voc_folder(dir.path());
  CHECK(set.images.size() == 1);
  CHECK(set.class_names.at(3) == "motorcycle");

  // Entities in text.
  io::write_file_atomic(dir / "e.xml",
                        "<annotation><object><name>a&amp;b&#x41;&#66;</name><bndbox><xmin>0</xmin><ymin>0</ymin>"
                        "<xmax>1</xmax><ymax>1</ymax></bndbox></object></annotation>");
  CHECK(io::read_voc_file(dir / "e.xml", {.class_names = {"a&bAB"}}).boxes.size() == 1);
}

TEST_CASE("Pascal VOC errors name the file line and element") {
  test::TempDir dir;
  io::write_file_atomic(dir / "bad.xml", "<annotation>\n<object>\n<name>car</name>\n</objekt>\n</annotation>\n");
  CHECK_THROWS_WITH_AS((void)io::read_voc_file(dir / "bad.xml"), doctest::Contains("bad.xml:4: end tag </objekt>"),
                       Error);
  io::write_file_atomic(dir / "nobox.xml", "<annotation>\n<object>\n<name>car</name>\n</object>\n</annotation>\n");
  CHECK_THROWS_WITH_AS((void)io::read_voc_file(dir / "nobox.xml"), doctest::Contains("nobox.xml:2: field 'bndbox'"),
                       Error);
  io::write_file_atomic(dir / "num.xml",
                        "<annotation><object><name>car</name><bndbox>\n<xmin>1O</xmin><ymin>0</ymin><xmax>1</xmax>"
                        "<ymax>1</ymax></bndbox></object></annotation>");
  CHECK_THROWS_WITH_AS((void)io::read_voc_file(dir / "num.xml"),
                       doctest::Contains("num.xml:2: field 'xmin': not a number (value '1O')"), Error);
  io::write_file_atomic(dir / "cls.xml",
                        "<annotation><object><name>tram</name><bndbox><xmin>0</xmin><ymin>0</ymin><xmax>1</xmax>"
                        "<ymax>1</ymax></bndbox></object></annotation>");
  CHECK_THROWS_WITH_AS((void)io::read_voc_file(dir / "cls.xml"), doctest::Contains("unknown class name"), Error);
  io::write_file_atomic(dir / "cut.xml", "<annotation><object>");
  CHECK_THROWS_WITH_AS((void)io::read_voc_file(dir / "cut.xml"), doctest::Contains("missing end tag"), Error);
  io::write_file_atomic(dir / "inv.xml",
                        "<annotation><object><name>car</name><bndbox><xmin>5</xmin><ymin>0</ymin><xmax>1</xmax>"
                        "<ymax>1</ymax></bndbox></object></annotation>");
  CHECK_THROWS_WITH_AS((void)io::read_voc_file(dir / "inv.xml"), doctest::Contains("xmax < xmin"), Error);
}

TEST_CASE("COCO data set and results array") {
  test::TempDir dir;
  io::write_file_atomic(dir / "gt.json", R"({
    "images": [{"id": 7, "file_name": "sub/00003.jpg", "width": 3840, "height": 2160},
               {"id": 9, "file_name": "empty.png", "width": 100, "height": 50}],
    "categories": [{"id": 1, "name": "car"}, {"id": 3, "name": "truck"}],
    "annotations": [{"id": 1, "image_id": 7, "category_id": 1, "bbox": [10, 20, 40, 20], "iscrowd": 0},
                    {"id": 2, "image_id": 7, "category_id": 3, "bbox": [0, 0, 4, 4]},
                    {"id": 3, "image_id": 7, "category_id": 3, "bbox": [0, 0, 400, 400], "iscrowd": 1}]})");
  io::write_file_atomic(dir / "pred.json",
                        R"([{"image_id": 7, "category_id": 3, "bbox": [1, 1, 4, 4], "score": 0.6}])");
  const auto gt = io::read_coco_dataset(dir / "gt.json");
  REQUIRE(gt.set.images.size() == 2);
  const auto& im = gt.set.images.at("00003");
  CHECK(im.width == 3840);
  REQUIRE(im.boxes.size() == 2);  // the crowd region is skipped
  CHECK(im.boxes[0].box == Box{30, 30, 40, 20});
  CHECK(im.boxes[0].class_id == 1);
  CHECK(gt.set.class_names.at(3) == "truck");
  CHECK(gt.set.images.at("empty").boxes.empty());
  const auto zb = io::read_coco_dataset(dir / "gt.json", {.zero_based_categories = true});
  CHECK(zb.set.images.at("00003").boxes[1].class_id == 1);
  CHECK(zb.set.class_names.at(0) == "car");

  const auto pred = io::read_coco_results(dir / "pred.json", gt);
  REQUIRE(pred.images.at("00003").boxes.size() == 1);
  CHECK(pred.images.at("00003").boxes[0].score == 0.6);
  CHECK(pred.images.at("00003").boxes[0].class_id == 3);
  CHECK(pred.images.at("empty").boxes.empty());
  CHECK(io::read_coco_results(dir / "pred.json", zb, {.zero_based_categories = true})
            .images.at("00003")
            .boxes[0]
            .class_id == 1);

  io::write_file_atomic(dir / "bad.json", R"([{"image_id": 8, "category_id": 3, "bbox": [1, 1, 4, 4], "score": 0.6}])");
  CHECK_THROWS_WITH_AS((void)io::read_coco_results(dir / "bad.json", gt), doctest::Contains("field '[0].image_id'"),
                       Error);
  io::write_file_atomic(dir / "bad2.json", R"([{"image_id": 7, "category_id": 3, "bbox": [1, 1, 4], "score": 0.6}])");
  CHECK_THROWS_WITH_AS((void)io::read_coco_results(dir / "bad2.json", gt), doctest::Contains("[0].bbox"), Error);
  io::write_file_atomic(dir / "bad3.json", "{\"images\": [");
  CHECK_THROWS_WITH_AS((void)io::read_coco_dataset(dir / "bad3.json"), doctest::Contains("invalid JSON"), Error);
  CHECK_THROWS_WITH_AS((void)io::read_coco_dataset(dir / "pred.json"), doctest::Contains("must be a JSON object"),
                       Error);
}
