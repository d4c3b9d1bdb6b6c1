<ServerManagerConfiguration>
  <!-- AWC Reader: one time step of an .awc file at a time, at a budget the
       user picks.  TimestepValues makes the time toolbar follow the file;
       the BitsPerVertex slider takes its range from the file through the
       information property BitsPerVertexRangeInfo (the pattern of
       ParaView's VDFReader "Refinement"). -->
  <ProxyGroup name="sources">
    <SourceProxy name="AWCReader"
                 class="vtkAWCReader"
                 label="AWC Reader">
      <Documentation
          short_help="Read an AWC compressed mesh sequence (.awc)."
          long_help="Reads a time series of one surface mesh compressed with the AWC wavelet codec, decoding only the requested time step at the chosen budget.">
        Reads an .awc file: a time series of one surface mesh with fixed
        connectivity, compressed with the AWC wavelet codec.  Only the
        requested time step is decoded.  The budget is everything stored
        (Full), a number of geometry bits per vertex (the slider's range is
        the file's largest stored rate), or an error target.  The field
        arrays AWCBitsPerVertex (bits read), AWCRelativeRMSEBound,
        AWCRelativeMaxErrorBound, AWCKGErrorBound (NaN where there is no
        bound), AWCDiagonal (their unit) and AWCDrift give each step's
        figures, to plot with Plot Global Variables Over Time; Drift says
        whether the step shown drifts.
      </Documentation>

      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            animateable="0"
                            number_of_elements="1"
                            panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The .awc file to read.</Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="TimestepValues"
                            information_only="1">
        <TimeStepsInformationHelper/>
        <Documentation>The time values of the file's frames.</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="TimeRange"
                            information_only="1">
        <TimeRangeInformationHelper/>
        <Documentation>
          The first and last time value of the file's frames (read-only;
          ParaView's time toolbar uses it).
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="BudgetMode"
                         command="SetBudgetMode"
                         number_of_elements="1"
                         default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Full"/>
          <Entry value="1" text="Bits per vertex"/>
          <Entry value="2" text="Relative RMSE"/>
          <Entry value="3" text="KG error"/>
          <Entry value="4" text="Relative max error"/>
        </EnumerationDomain>
        <Documentation>
          What limits the bits read per frame: nothing (Full), BitsPerVertex,
          or TargetError in one error metric (relative RMSE and relative max
          error: fraction of the first frame's bounding-box diagonal; KG
          error: percent).
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="BitsPerVertexRangeInfo"
                            command="GetBitsPerVertexRange"
                            number_of_elements="2"
                            default_values="0 0"
                            information_only="1">
        <SimpleDoubleInformationHelper/>
        <Documentation>
          The range of BitsPerVertex (read-only): 0 to the largest geometry
          bits per vertex any frame of the file stores, rounded up to two
          significant digits (a file written at 4 bits per vertex stores
          3.9996: the slider's top reads 4 and everything).  A script reads
          it with reader.GetProperty('BitsPerVertexRangeInfo')[:].
        </Documentation>
      </DoubleVectorProperty>

      <!-- The slider starts at the file's largest rate (default_mode "max").
           ParaView replaces a value given when the proxy is created by the
           domain's default when it equals default_values, so the default
           is 0, which no one asks for at creation (a plausible rate such
           as 4 would be lost), rather than a placeholder shown in the help
           and on a file that cannot be read. -->
      <DoubleVectorProperty name="BitsPerVertex"
                            command="SetBitsPerVertex"
                            number_of_elements="1"
                            default_values="0"
                            animateable="0"
                            information_property="BitsPerVertexRangeInfo">
        <DoubleRangeDomain name="range" default_mode="max">
          <RequiredProperties>
            <Property name="BitsPerVertexRangeInfo" function="Range"/>
          </RequiredProperties>
        </DoubleRangeDomain>
        <Documentation>
          Geometry bits read per vertex of each frame (BudgetMode "Bits per
          vertex").  Starts at the top of the slider, the file's largest
          stored rate: full quality.  Below the file's reference budget
          P-frames drift (see Drift).  In Python, BitsPerVertex=0 given when
          the reader is created means that start; set 0 afterwards to read
          no geometry bits.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="BudgetMode"
                                   value="1"/>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="TargetError"
                            command="SetTargetError"
                            number_of_elements="1"
                            default_values="0.0001">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Error target of the error budget modes: the least stored bits whose
          recorded error is at or below it are read.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="or">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="BudgetMode" value="2"/>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="BudgetMode" value="3"/>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="BudgetMode" value="4"/>
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="ReferenceBitsPerVertexInfo"
                            command="GetReferenceBitsPerVertex"
                            number_of_elements="1"
                            default_values="0"
                            information_only="1">
        <SimpleDoubleInformationHelper/>
        <Documentation>
          The file's reference budget: bits per vertex at or above which
          P-frames decode without drift.
        </Documentation>
      </DoubleVectorProperty>

      <!-- Shown read-only in the panel (information properties are shown
           when they have a panel_visibility): whether the budget drifts,
           instead of a warning at every budget below the reference.  It
           follows the budget, not the step: ParaView reads information
           properties before it updates the data. -->
      <StringVectorProperty name="DriftInfo"
                            label="Drift"
                            command="GetDriftStatus"
                            number_of_elements="1"
                            information_only="1"
                            panel_visibility="default">
        <SimpleStringInformationHelper/>
        <Documentation>
          Whether the budget makes P-frames drift (read-only): "yes (below B
          bpv)" when BitsPerVertex is below the file's reference budget B
          bits per vertex, so that the P-frames read from such references
          drift and their error bounds do not hold; "no (drifts below B
          bpv)", "no (full budget)", "no (I-frames only)" for a file without
          P-frames, or "per step (AWCDrift)" for an error target, which picks
          each frame's bits as it is read.  The field array AWCDrift says
          which steps drift.
        </Documentation>
      </StringVectorProperty>

      <StringVectorProperty name="FrameTypeInfo"
                            command="GetFrameType"
                            number_of_elements="1"
                            information_only="1">
        <SimpleStringInformationHelper/>
        <Documentation>
          The frame type of the step last read, "I" or "P" (read-only; a
          script reads it with reader.GetProperty('FrameTypeInfo')[0]).
        </Documentation>
      </StringVectorProperty>

      <StringVectorProperty name="PointArrayInfo"
                            information_only="1">
        <ArraySelectionInformationHelper attribute_name="Point"/>
      </StringVectorProperty>

      <StringVectorProperty name="PointArrayStatus"
                            command="SetPointArrayStatus"
                            number_of_elements="0"
                            repeat_command="1"
                            number_of_elements_per_command="2"
                            element_types="2 0"
                            information_property="PointArrayInfo"
>
        <ArraySelectionDomain name="array_list">
          <RequiredProperties>
            <Property name="PointArrayInfo" function="ArrayList"/>
          </RequiredProperties>
        </ArraySelectionDomain>
        <Documentation>Point arrays to read; the others are never decoded.</Documentation>
      </StringVectorProperty>

      <StringVectorProperty name="CellArrayInfo"
                            information_only="1">
        <ArraySelectionInformationHelper attribute_name="Cell"/>
      </StringVectorProperty>

      <StringVectorProperty name="CellArrayStatus"
                            command="SetCellArrayStatus"
                            number_of_elements="0"
                            repeat_command="1"
                            number_of_elements_per_command="2"
                            element_types="2 0"
                            information_property="CellArrayInfo"
>
        <ArraySelectionDomain name="array_list">
          <RequiredProperties>
            <Property name="CellArrayInfo" function="ArrayList"/>
          </RequiredProperties>
        </ArraySelectionDomain>
        <Documentation>Cell arrays to read; the others are never decoded.</Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="FieldBitsPerValue"
                            command="SetFieldBitsPerValue"
                            number_of_elements="1"
                            default_values="0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="32"/>
        <Documentation>
          Bits per value read of each lossy point array; 0 (default) reads
          everything stored, which keeps the writer's guaranteed error.
          Lower values read faster and coarser: field data
          AWCArrayMaxErrorBound then reports inf (no bound) and
          AWCArrayDrift whether P-frames drift.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="ReferenceMemoryMB"
                         command="SetReferenceMemoryMB"
                         number_of_elements="1"
                         default_values="64"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="4096"/>
        <Documentation>
          Megabytes of decoded reference frames kept between time steps
          (default 64), and as much again for the arrays' decoded states. A
          step whose references are kept decodes its own stream only, so
          scrubbing the time slider back and forth replays a chain of
          P-frames or a group once instead of at every jump; with arrays
          selected, a jump goes on from the nearest kept state of their
          chains.
          The few frames playback needs are always kept; decoded values do
          not depend on it.
        </Documentation>
      </IntVectorProperty>

      <Hints>
        <ReaderFactory extensions="awc"
                       file_description="AWC Compressed Mesh Sequence"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
