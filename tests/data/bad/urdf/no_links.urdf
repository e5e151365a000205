<?xml version="1.0"?>
<robot name="no_links">
</robot>
