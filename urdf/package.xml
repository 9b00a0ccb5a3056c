<?xml version="1.0"?>
<package format="2">
  <name>drake_wmr</name>
  <version>0.1.0</version>
  <description>Models of drake-wmr: the paper's two-wheeled mobile robot.</description>
  <maintainer email="drake-wmr@example.invalid">drake-wmr developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
