<?xml version="1.0" encoding="UTF-8"?>
<!-- A timelight project is a JSON file whose object starts with its format version,
     {"timelight": 1, "mode": ...} (docs/project-format.md). Projects keep the .json extension,
     so the type is told from JSON by its content: sniffing finds this subclass of application/json
     and wins over the extension's match. -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-timelight-project">
    <comment>timelight project</comment>
    <sub-class-of type="application/json"/>
    <icon name="timelight"/>
    <magic priority="80">
      <match type="string" value="&quot;timelight&quot;" offset="0:64"/>
    </magic>
  </mime-type>
</mime-info>
