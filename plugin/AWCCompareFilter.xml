<ServerManagerConfiguration>
  <!-- AWC Compare: error of a decoded series against its original, per
       point (for colouring) and per step (field data, for Plot Global
       Variables Over Time). -->
  <ProxyGroup name="filters">
    <SourceProxy name="AWCCompareFilter"
                 class="vtkAWCCompareFilter"
                 label="AWC Compare">
      <Documentation
          short_help="Error of a decoded mesh against the original."
          long_help="Adds the per-point error magnitude and the step's RMSE, max and KG error of a decoded mesh against the original.">
        Compares a decoded mesh (for example an AWC Reader) with the
        original it was written from (same points in the same order).  Select
        both sources in the Pipeline Browser (Ctrl-click, in either order)
        and pick Filters > AWC > AWC Compare: the one from an AWC reader is
        taken as decoded (when both or neither are, the first selected is the
        original).  Change Input (right-click on the filter) sets Input and
        Decoded explicitly.  The output is the decoded mesh with the point
        array ErrorMagnitude (coloured by) and the field arrays RMSE and
        MaxError (absolute) and KGError (percent), next to the reader's own
        AWC* field arrays.  Apply Plot Global Variables Over Time to see the
        error against time.
      </Documentation>

      <!-- Repeatable so that the two sources selected together reach the
           filter (ParaView puts every selected source on the first input
           port and greys out filters whose first port takes one input).
           The clean command empties port 0 only, keeping Decoded. -->
      <InputProperty name="Input"
                     command="AddInputConnection"
                     clean_command="RemoveAllOriginalConnections"
                     multiple_input="1"
                     port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Documentation>
          The original mesh series, or the original and the decoded series
          together (the one from an AWC reader is the decoded one).
        </Documentation>
      </InputProperty>

      <!-- Optional: with it required, ParaView would open its input dialog
           with every selected source on Input and Decoded empty. -->
      <InputProperty name="Decoded" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Documentation>
          The decoded mesh series (same points, same order), when Input holds
          the original only.
        </Documentation>
        <Hints>
          <Optional/>
        </Hints>
      </InputProperty>

      <Hints>
        <ShowInMenu category="AWC"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
